#include "algorithms/curriculum/module_selector.h"

#include <gtest/gtest.h>

#include <numeric>

#include "engine/core/check.h"

namespace im3hrl::algorithms::curriculum {
namespace {

TEST(CompetenceQueue, CompetenceAndProgressOnHandMadeQueues) {
  CompetenceQueue q(300);
  EXPECT_EQ(q.Competence(), 0.0);  // n <= 2: nothing to measure yet
  // 10 failures then 10 successes: w = 10, C = 10/10, LP = (10 − 0)/10.
  for (int i = 0; i < 10; ++i) q.Push(false);
  for (int i = 0; i < 10; ++i) q.Push(true);
  EXPECT_DOUBLE_EQ(q.Competence(), 1.0);
  EXPECT_DOUBLE_EQ(q.LearningProgress(), 1.0);
  // 5 more failures: n = 25, w = 12; the last 12 hold 7 successes, the 12 before them 3.
  for (int i = 0; i < 5; ++i) q.Push(false);
  EXPECT_DOUBLE_EQ(q.Competence(), 7.0 / 12.0);
  EXPECT_DOUBLE_EQ(q.LearningProgress(), (7.0 - 3.0) / 12.0);
  // Forgetting shows as negative progress: 12 more failures, n = 37, w = 18; the last 18
  // hold 1 success, the 18 before them 9.
  for (int i = 0; i < 12; ++i) q.Push(false);
  EXPECT_DOUBLE_EQ(q.Competence(), 1.0 / 18.0);
  EXPECT_DOUBLE_EQ(q.LearningProgress(), (1.0 - 9.0) / 18.0);
}

TEST(CompetenceQueue, KeepsTwoWindowsOnly) {
  CompetenceQueue q(3);
  for (int i = 0; i < 100; ++i) q.Push(true);
  for (int i = 0; i < 3; ++i) q.Push(false);
  EXPECT_EQ(q.size(), 6);
  EXPECT_DOUBLE_EQ(q.Competence(), 0.0);
  EXPECT_DOUBLE_EQ(q.LearningProgress(), -1.0);
}

TEST(MixWithUniform, SumsToOneAndRespectsEpsilon) {
  const std::vector<double> p = MixWithUniform({0.0, 0.3, 0.1, 0.0}, 0.4);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(p[0], 0.1);  // ε/N only
  EXPECT_DOUBLE_EQ(p[1], 0.1 + 0.6 * 0.75);
  EXPECT_DOUBLE_EQ(p[2], 0.1 + 0.6 * 0.25);
  for (double v : MixWithUniform({0, 0, 0}, 0.4)) EXPECT_DOUBLE_EQ(v, 1.0 / 3);  // fallback
}

ModuleSelector SelectorWithHistory(Selection selection) {
  ModuleSelectorConfig config;
  config.selection = selection;
  config.window = 10;
  ModuleSelector selector(config, 3);
  // Module 0: learnt (C = 1, LP = 0.5); module 1: learning (C = 0.5, LP = 0.5); module 2: flat.
  for (int i = 0; i < 20; ++i) selector.Record(0, i >= 5);
  for (int i = 0; i < 20; ++i) selector.Record(1, i >= 15);
  for (int i = 0; i < 20; ++i) selector.Record(2, false);
  selector.Update();
  return selector;
}

TEST(ModuleSelector, LpFollowsAbsoluteProgress) {
  const ModuleSelector s = SelectorWithHistory(Selection::kLp);
  EXPECT_DOUBLE_EQ(s.Competence()[0], 1.0);
  EXPECT_DOUBLE_EQ(s.LearningProgress()[0], 0.5);
  EXPECT_DOUBLE_EQ(s.Competence()[1], 0.5);
  EXPECT_DOUBLE_EQ(s.LearningProgress()[1], 0.5);
  const std::vector<double>& p = s.probabilities();
  EXPECT_NEAR(p[0], 0.4 / 3 + 0.6 * 0.5, 1e-12);  // eq. 9
  EXPECT_NEAR(p[1], p[0], 1e-12);
  EXPECT_NEAR(p[2], 0.4 / 3, 1e-12);
}

TEST(ModuleSelector, ClpPrefersModulesThatAreNotYetMastered) {
  const ModuleSelector s = SelectorWithHistory(Selection::kClp);
  const std::vector<double>& p = s.probabilities();
  // eq. 10: weights (1 − C)|LP| = 0, 0.25, 0 → all of the (1 − ε) share goes to module 1.
  EXPECT_NEAR(p[0], 0.4 / 3, 1e-12);
  EXPECT_NEAR(p[1], 0.4 / 3 + 0.6, 1e-12);
  EXPECT_NEAR(p[2], 0.4 / 3, 1e-12);
}

// eq. 10 on hand-made queues: a mastered module (C = 1, |LP| > 0) and a stalled one (|LP| = 0)
// weigh nothing; two learning modules share (1 − ε) as (1 − C)|LP|; when every weight is zero
// (all mastered or stalled) p falls back to uniform.
TEST(ModuleSelector, ClpWeightsByOneMinusCompetenceTimesAbsoluteProgress) {
  ModuleSelectorConfig config;
  config.selection = Selection::kClp;
  config.window = 10;
  ModuleSelector s(config, 4);
  for (int i = 0; i < 20; ++i) s.Record(0, i >= 10);           // C = 1, LP = 1: mastered
  for (int i = 0; i < 20; ++i) s.Record(1, i % 2 == 0);        // C = 0.5, LP = 0: stalled
  for (int i = 0; i < 20; ++i) s.Record(2, i >= 16);           // C = 0.4, LP = 0.4 → w = 0.24
  for (int i = 0; i < 20; ++i) s.Record(3, i >= 12 || i < 4);  // C = 0.8, LP = 0.4 → w = 0.08
  s.Update();
  EXPECT_DOUBLE_EQ(s.Competence()[0], 1.0);
  EXPECT_DOUBLE_EQ(s.LearningProgress()[1], 0.0);
  const std::vector<double>& p = s.probabilities();
  EXPECT_NEAR(p[0], 0.1, 1e-12);
  EXPECT_NEAR(p[1], 0.1, 1e-12);
  EXPECT_NEAR(p[2], 0.1 + 0.6 * 0.24 / 0.32, 1e-12);
  EXPECT_NEAR(p[3], 0.1 + 0.6 * 0.08 / 0.32, 1e-12);

  ModuleSelector stalled(config, 2);
  for (int i = 0; i < 20; ++i) stalled.Record(0, i >= 10);  // mastered
  for (int i = 0; i < 20; ++i) stalled.Record(1, false);    // never, no progress
  stalled.Update();
  EXPECT_DOUBLE_EQ(stalled.probabilities()[0], 0.5);
  EXPECT_DOUBLE_EQ(stalled.probabilities()[1], 0.5);
}

TEST(ModuleSelector, RandomStaysUniformAndSamplingFollowsP) {
  const ModuleSelector uniform = SelectorWithHistory(Selection::kRandom);
  for (double v : uniform.probabilities()) EXPECT_DOUBLE_EQ(v, 1.0 / 3);
  const ModuleSelector clp = SelectorWithHistory(Selection::kClp);
  engine::Rng rng(1, "test.select");
  std::vector<int> counts(3, 0);
  for (int i = 0; i < 30000; ++i) ++counts[clp.Sample(rng)];
  EXPECT_NEAR(counts[1] / 30000.0, 0.4 / 3 + 0.6, 0.01);
}

// The spec's names are the table's; the config holds the enum (an unknown name is a spec error,
// tests/experiments/validate_messages_test.cc).
TEST(ModuleSelector, SelectionNamesAreTheSpecsWords) {
  EXPECT_EQ(engine::ChoiceName(Selection::kLp, kSelectionNames), "lp");
  EXPECT_EQ(engine::ChoiceName(Selection::kClp, kSelectionNames), "clp");
  EXPECT_EQ(engine::ChoiceName(Selection::kRandom, kSelectionNames), "random");
  EXPECT_EQ(ModuleSelectorConfig{}.selection, Selection::kLp);
}

}  // namespace
}  // namespace im3hrl::algorithms::curriculum
