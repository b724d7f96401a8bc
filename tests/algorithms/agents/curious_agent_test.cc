#include "algorithms/agents/curious_agent.h"

#include <gtest/gtest.h>

#include "engine/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"

namespace im3hrl::algorithms::agents {
namespace {

sim::fixtures::PointMassConfig PointMass() {
  return PointMassTask({"reach", "reach", "distractor"});
}
engine::ScheduleConfig Schedule(int epochs) { return SmallSchedule(epochs, 10, 30); }

CuriousConfig SmallCurious() {
  CuriousConfig config;
  config.learner.ddpg.hidden_units = 64;
  return config;
}

class LastEvaluation : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow& row) override { last = row; }
  void OnCurriculum(int64_t, const engine::CurriculumState& state) override { curriculum = state; }
  void OnTrain(int64_t, const std::vector<float>& metrics) override { train = metrics; }
  engine::EvaluationRow last;
  engine::CurriculumState curriculum;
  std::vector<float> train;
};

TEST(CuriousAgent, ExplorationNoiseStaysInTheActionBoxAndExploitIsDeterministic) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(1);
  CuriousAgent agent(SmallCurious(), {env, schedule, 1});
  std::vector<float> obs(env.layout().obs_dim, 0.1f), goal(env.layout().goal_dim(), 0.0f);
  float a[2], b[2];
  engine::Rng r1(1, "act"), r2(2, "act");
  agent.Act(obs.data(), 0, goal.data(), engine::ActMode::kExploit, r1, a);
  agent.Act(obs.data(), 0, goal.data(), engine::ActMode::kExploit, r2, b);
  EXPECT_EQ(a[0], b[0]);
  EXPECT_EQ(a[1], b[1]);
  bool differs = false;
  for (int i = 0; i < 200; ++i) {
    agent.Act(obs.data(), 0, goal.data(), engine::ActMode::kExplore, r1, b);
    for (float v : b) {
      EXPECT_GE(v, -1.0f);
      EXPECT_LE(v, 1.0f);
    }
    differs |= b[0] != a[0];
  }
  EXPECT_TRUE(differs);
}

// A learning check on the placeholder point-mass env: reaching a 2-D goal within 0.1 is easy for
// DDPG+HER, so 600 training episodes (seeded, so this is deterministic) must bring both reach
// modules above 80 % while the distractor stays at 0 and receives the ε share of selection.
TEST(CuriousAgent, LearnsToReachOnThePointMass) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(15);
  CuriousAgent agent(SmallCurious(), {env, schedule, 3});
  LastEvaluation observer;
  engine::RunTrial(env, agent, schedule, 3, observer);
  EXPECT_GE(observer.last.success[0], 0.8);
  EXPECT_GE(observer.last.success[1], 0.8);
  EXPECT_EQ(observer.last.success[2], 0.0);
  EXPECT_NEAR(observer.curriculum.probability[2], 0.4 / 3, 0.02);  // no progress: ε/N only
  EXPECT_GT(observer.curriculum.competence[0], 0.5);
  ASSERT_EQ(observer.train.size(), CuriousAgent::MetricNames().size());
  EXPECT_LE(observer.train[2], 0.0f);    // Q of {-1, 0} rewards is non-positive
  EXPECT_GE(observer.train[2], -50.0f);  // and above −1/(1−γ)
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
