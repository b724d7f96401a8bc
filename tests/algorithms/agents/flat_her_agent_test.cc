#include "algorithms/agents/flat_her_agent.h"

#include <gtest/gtest.h>

#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"

namespace im3hrl::algorithms::agents {
namespace {

class LastEvaluation : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow& row) override { last = row; }
  void OnCurriculum(int64_t, const engine::CurriculumState&) override {}
  void OnTrain(int64_t, const std::vector<float>&) override {}
  engine::EvaluationRow last;
};

// Both reaches are about the same point: achievable together only rarely.
sim::fixtures::PointMassConfig TwoReaches() { return PointMassTask({"reach", "reach"}); }

TEST(FlatHerAgent, EpisodesPursueEveryModulesGoal) {
  sim::fixtures::PointMassEnv env(TwoReaches());
  engine::ScheduleConfig schedule;
  FlatHerConfig config;
  config.learner.ddpg.hidden_units = 16;
  FlatHerAgent agent(config, {env, schedule, 1});
  engine::Episode episode;
  engine::RunEpisode(env, agent, 0, engine::ActMode::kExplore, 1, "test", 0, 0, episode);
  EXPECT_NE(episode.goal[0], 0.0f);  // slot of module 0
  EXPECT_NE(episode.goal[2], 0.0f);  // slot of module 1 too
}

TEST(FlatReplay, RewardNeedsEveryModuleAndRelabelsEverySlot) {
  sim::fixtures::PointMassEnv env(TwoReaches());
  replay::FlatReplay all(env, replay::ReplayConfig{}, 1, 4, replay::FlatReward::kAll, 0.05);
  const float ag[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  const float both[4] = {0.01f, 0.0f, 0.0f, 0.01f};
  const float one[4] = {0.01f, 0.0f, 0.5f, 0.0f};
  EXPECT_EQ(all.Reward(ag, both), 0.0f);
  EXPECT_EQ(all.Reward(ag, one), -1.0f);
  replay::FlatReplay concatenated(env, replay::ReplayConfig{}, 1, 4,
                                  replay::FlatReward::kConcatenated, 0.05);
  const float spread[4] = {0.04f, 0.0f, 0.04f, 0.0f};  // each within 0.1, together 0.057 > 0.05
  EXPECT_EQ(concatenated.Reward(ag, spread), -1.0f);
  EXPECT_EQ(all.Reward(ag, spread), 0.0f);
}

// With a single module the flat agent is plain HER+DDPG: reaching 2-D goals within 0.1 must be
// learnt within 600 seeded training episodes (random actions succeed < 5 % of the time).
TEST(FlatHerAgent, IsPlainHerWithOneModuleAndLearnsToReach) {
  sim::fixtures::PointMassConfig one = TwoReaches();
  one.modules = {"reach"};
  sim::fixtures::PointMassEnv env(one);
  engine::ScheduleConfig schedule;
  schedule.epochs = 15;
  schedule.cycles = 10;
  schedule.workers = 2;
  schedule.updates = 20;
  schedule.batch_size = 128;
  schedule.eval_episodes = 40;
  FlatHerConfig config;
  config.learner.ddpg.hidden_units = 64;
  FlatHerAgent agent(config, {env, schedule, 2});
  LastEvaluation observer;
  engine::RunTrial(env, agent, schedule, 2, observer);
  EXPECT_GE(observer.last.success[0], 0.8);
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
