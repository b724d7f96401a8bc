#include "algorithms/agents/mg_me_agent.h"

#include <gtest/gtest.h>

#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"

namespace im3hrl::algorithms::agents {
namespace {

class Recorder : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow& row) override { last = row; }
  void OnCurriculum(int64_t, const engine::CurriculumState&) override {}
  void OnTrain(int64_t, const std::vector<float>& metrics) override {
    experts.push_back(static_cast<int>(metrics[4]));
  }
  engine::EvaluationRow last;
  std::vector<int> experts;
};

sim::fixtures::PointMassConfig PointMass() { return PointMassTask({"reach", "reach"}); }
engine::ScheduleConfig Schedule(int epochs) { return SmallSchedule(epochs, 5, 20); }

TEST(MgMeAgent, TrainsOneExpertPerEpochInTurnAndRollsOutWithIt) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(4);
  MgMeConfig config;
  config.learner.ddpg.hidden_units = 32;
  MgMeAgent agent(config, {env, schedule, 1});
  Recorder recorder;
  engine::RunTrial(env, agent, schedule, 1, recorder);
  ASSERT_EQ(recorder.experts.size(), 20u);
  for (int cycle = 0; cycle < 20; ++cycle) EXPECT_EQ(recorder.experts[cycle], (cycle / 5) % 2);
  engine::Rng rng(1, "x");
  EXPECT_EQ(agent.SelectModule(rng), agent.current_expert());
}

// As in the reference (only the trained policy's store_episode runs), an expert's input
// statistics change only while it trains, so the weights of the others stay matched to them.
TEST(MgMeAgent, OnlyTheExpertInTrainingUpdatesItsNormalizer) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(1);  // one epoch: expert 0 only
  MgMeConfig config;
  config.learner.ddpg.hidden_units = 32;
  MgMeAgent agent(config, {env, schedule, 3});
  const double untouched = agent.expert(1).obs_normalizer().count();
  Recorder recorder;
  engine::RunTrial(env, agent, schedule, 3, recorder);
  EXPECT_GT(agent.expert(0).obs_normalizer().count(), untouched + 100);
  EXPECT_EQ(agent.expert(1).obs_normalizer().count(), untouched);
}

TEST(MgMeAgent, LpSelectionUsesTheLearningProgress) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(1);
  MgMeConfig config;
  config.expert_selection = ExpertSelection::kLp;
  config.learner.ddpg.hidden_units = 32;
  // Module 1 improves, module 0 stays flat: with ε = 0 every choice must be module 1.
  config.selector.epsilon = 0.0;
  MgMeAgent lp_agent(config, {env, schedule, 2});
  for (int i = 0; i < 20; ++i) lp_agent.RecordSelfEvaluation(1, i >= 10);
  for (int i = 0; i < 20; ++i) lp_agent.RecordSelfEvaluation(0, false);
  lp_agent.EndRolloutCall();
  std::vector<float> metrics;
  for (int c = 0; c < schedule.cycles; ++c) lp_agent.TrainCycle(metrics);
  EXPECT_EQ(lp_agent.current_expert(), 1);
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
