// Episodes on several lanes (RunTrial with more envs, Agent::PrepareLanes): every number a trial
// reports is bit-identical to the one-lane run, for each learning agent — the lanes act on
// buffers of their own and the episodes reach the agent in slot order.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/flat_her_agent.h"
#include "algorithms/agents/im3hrl_agent.h"
#include "algorithms/agents/mg_me_agent.h"
#include "engine/core/parallel_for.h"
#include "tests/algorithms/agent_fixtures.h"

namespace im3hrl::algorithms::agents {
namespace {

// Every row the trial hands its observer, flattened to floats in call order.
class Everything : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow& row) override {
    values.push_back(static_cast<float>(row.episode));
    values.insert(values.end(), row.success.begin(), row.success.end());
    values.push_back(row.success_achievable);
  }
  void OnCurriculum(int64_t, const engine::CurriculumState& state) override {
    for (const std::vector<float>* v :
         {&state.competence, &state.learning_progress, &state.probability}) {
      values.insert(values.end(), v->begin(), v->end());
    }
  }
  void OnTrain(int64_t, const std::vector<float>& metrics) override {
    values.insert(values.end(), metrics.begin(), metrics.end());
  }
  std::vector<float> values;
};

sim::fixtures::PointMassConfig Task() { return PointMassTask({"reach", "reach", "distractor"}); }

// A 3-epoch trial (2 workers × 2 envs, 30 evaluation episodes per epoch) of the agent `make`
// builds, its episodes on `lanes` lanes.
template <typename Make>
std::vector<float> Trial(int lanes, Make make) {
  sim::fixtures::PointMassEnv env(Task());
  std::vector<std::unique_ptr<sim::fixtures::PointMassEnv>> own;
  std::vector<engine::ModularGoalEnv*> more;
  for (int l = 1; l < lanes; ++l) {
    own.push_back(std::make_unique<sim::fixtures::PointMassEnv>(Task()));
    more.push_back(own.back().get());
  }
  engine::ScheduleConfig schedule = SmallSchedule(3, 5, 30);
  schedule.updates = 5;
  auto agent = make(engine::AgentContext{env, schedule, 4});
  Everything observer;
  engine::RunTrial(env, *agent, schedule, 4, observer, nullptr, nullptr, {more});
  return observer.values;
}

template <typename Make>
void ExpectSameBitsOnOneTwoAndThreeLanes(Make make) {
  const std::vector<float> one = Trial(1, make);
  ASSERT_GT(one.size(), 100u);
  EXPECT_TRUE(SameBits(Trial(2, make), one)) << "2 lanes";
  EXPECT_TRUE(SameBits(Trial(3, make), one)) << "3 lanes";
}

CuriousConfig SmallCurious() {
  CuriousConfig config;
  config.learner.ddpg.hidden_units = 32;
  return config;
}

TEST(RolloutLanes, CuriousReportsTheSameBitsOnOneTwoAndThreeLanes) {
  ExpectSameBitsOnOneTwoAndThreeLanes([](const engine::AgentContext& context) {
    return std::make_unique<CuriousAgent>(SmallCurious(), context);
  });
}

TEST(RolloutLanes, MgMeAndFlatHerReportTheSameBitsOnOneTwoAndThreeLanes) {
  ExpectSameBitsOnOneTwoAndThreeLanes([](const engine::AgentContext& context) {
    MgMeConfig config;
    config.learner.ddpg.hidden_units = 32;
    return std::make_unique<MgMeAgent>(config, context);
  });
  ExpectSameBitsOnOneTwoAndThreeLanes([](const engine::AgentContext& context) {
    FlatHerConfig config;
    config.learner.ddpg.hidden_units = 32;
    return std::make_unique<FlatHerAgent>(config, context);
  });
}

// IM3HRL's high level proposes goals on the lanes (its proposal spread is kept in Store, in
// slot order) and FGRS relabels after its warm-up: its train/ series include both.
TEST(RolloutLanes, Im3hrlReportsTheSameBitsOnOneTwoAndThreeLanes) {
  ExpectSameBitsOnOneTwoAndThreeLanes([](const engine::AgentContext& context) {
    Im3hrlConfig config;
    config.learner.ddpg.hidden_units = 32;
    config.high_level.ddpg.hidden_units = 32;
    config.model.ensemble.hidden_units = {32, 32};
    config.model.ensemble.weight_decay = {};
    config.model.warmup_episodes = 20;
    config.model.train_steps = 5;
    config.model.scaler_samples = 200;
    config.fgrs.max_horizon = 3;
    auto agent = std::make_unique<Im3hrlAgent>(config, context);
    return agent;
  });
}

// A lane count the build cannot use is reduced, not refused: without OpenMP one lane runs.
TEST(RolloutLanes, TheLanesPreparedFollowTheBuild) {
  sim::fixtures::PointMassEnv env(Task());
  const engine::ScheduleConfig schedule = SmallSchedule(1, 1, 3);
  CuriousAgent agent(SmallCurious(), {env, schedule, 1});
  EXPECT_EQ(agent.PrepareLanes(engine::UsableThreads(4)), engine::HaveParallelThreads() ? 4 : 1);
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
