#include "engine/results/final_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace im3hrl::engine {
namespace {

// A trial of modules (reach, distractor1) whose last evaluation row is `success`, `episodes`;
// an earlier row holds other numbers that must not count.
TrialResults Trial(const std::string& method, int64_t seed, std::vector<float> success,
                   std::vector<int> episodes) {
  TrialResults t;
  t.method = method;
  t.seed = seed;
  t.modules = {"reach", "distractor1"};
  t.eval_episode = {0, 100};
  t.eval_success = {0.9f, 0.9f, success[0], success[1]};
  t.eval_episodes = {7, 7, episodes[0], episodes[1]};
  return t;
}

TEST(FinalEvaluation, IsTheLastRowOfATrial) {
  const std::vector<ModuleEvaluation> e = FinalEvaluation(Trial("A", 0, {0.5f, 0.0f}, {4, 3}));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].module, "reach");
  EXPECT_EQ(e[0].success, 0.5);
  EXPECT_EQ(e[0].episodes, 4);
  EXPECT_EQ(e[1].module, "distractor1");
  EXPECT_EQ(e[1].episodes, 3);
  EXPECT_EQ(e[1].seeds, 1);
  TrialResults empty = Trial("A", 0, {0, 0}, {0, 0});
  empty.eval_episode.clear();
  EXPECT_TRUE(FinalEvaluation(empty).empty());
}

TEST(FinalEvaluation, AveragesOverTheSeedsWhereAModuleWasEvaluated) {
  RunResults run;
  TrialResults not_started = Trial("B", 0, {0, 0}, {0, 0});
  not_started.eval_episode.clear();
  run.trials = {not_started, Trial("A", 0, {0.25f, NAN}, {4, 0}),
                Trial("A", 1, {0.75f, NAN}, {4, 0}), Trial("A", 2, {NAN, NAN}, {0, 0}),
                Trial("B", 1, {1.0f, 0.0f}, {2, 2})};
  const std::vector<MethodEvaluation> methods = FinalEvaluationAcrossSeeds(run);
  ASSERT_EQ(methods.size(), 2u);
  EXPECT_EQ(methods[0].method, "A");  // B's first trial has no evaluation yet
  const ModuleEvaluation& reach = methods[0].modules[0];
  EXPECT_EQ(reach.module, "reach");
  EXPECT_EQ(reach.success, 0.5);  // seeds 0 and 1; seed 2 had no reach episode
  EXPECT_EQ(reach.episodes, 8);
  EXPECT_EQ(reach.seeds, 2);
  const ModuleEvaluation& distractor = methods[0].modules[1];
  EXPECT_TRUE(std::isnan(distractor.success));
  EXPECT_EQ(distractor.seeds, 0);
  EXPECT_EQ(methods[1].method, "B");
  EXPECT_EQ(methods[1].modules[0].success, 1.0);
  EXPECT_EQ(methods[1].modules[0].seeds, 1);
  EXPECT_EQ(methods[1].modules[1].episodes, 2);
}

}  // namespace
}  // namespace im3hrl::engine
