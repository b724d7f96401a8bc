#include "engine/run/trial_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "tests/engine/fake_agent.h"
#include "tests/engine/fake_env.h"

namespace im3hrl::engine {
namespace {

using fake::FakeAgent;
using fake::FakeAgentConfig;
using fake::FakeEnv;
using fake::FakeEnvConfig;
using ::testing::HasSubstr;

// Records everything the loop reports.
class RecordingObserver : public TrialObserver {
 public:
  void OnEvaluation(const EvaluationRow& row) override { evaluations.push_back(row); }
  void OnCurriculum(int64_t episode, const CurriculumState& state) override {
    curriculum_episodes.push_back(episode);
    curriculum.push_back(state);
  }
  void OnTrain(int64_t episode, const std::vector<float>& metrics) override {
    train_episodes.push_back(episode);
    train.push_back(metrics);
  }
  std::vector<EvaluationRow> evaluations;
  std::vector<int64_t> curriculum_episodes, train_episodes;
  std::vector<CurriculumState> curriculum;
  std::vector<std::vector<float>> train;
};

ScheduleConfig SmallSchedule() {
  ScheduleConfig s;
  s.epochs = 4;
  s.cycles = 5;
  s.workers = 10;
  s.envs_per_worker = 2;
  s.updates = 0;
  s.eval_episodes = 6;
  s.p_eval = 0.3;
  return s;
}

TEST(TrialRunner, ReportsOneRowPerEpochCycleAndEvaluation) {
  FakeEnv env;
  FakeAgent agent({}, env.layout());
  RecordingObserver observer;
  const ScheduleConfig schedule = SmallSchedule();
  RunTrial(env, agent, schedule, 1, observer);

  ASSERT_EQ(observer.evaluations.size(), 5u);  // before training + one per epoch
  EXPECT_EQ(observer.evaluations.front().epoch, -1);
  EXPECT_EQ(observer.evaluations.back().episode, TotalTrainingEpisodes(schedule));
  EXPECT_EQ(observer.evaluations.back().env_steps, TotalTrainingEpisodes(schedule) * 50);
  ASSERT_EQ(observer.curriculum.size(), 20u);  // epochs × cycles
  EXPECT_EQ(observer.curriculum_episodes.front(), 20);
  EXPECT_EQ(observer.train.size(), 20u);
  // Self-evaluation is decided per worker and rollout call: about p_eval of them, each
  // covering envs_per_worker episodes; all episodes are stored (store_self_evaluation).
  EXPECT_EQ(agent.stored(), 400);
  EXPECT_EQ(agent.self_evaluations() % 2, 0);
  EXPECT_NEAR(agent.self_evaluations() / 400.0, 0.3, 0.1);
  EXPECT_EQ(agent.last_stored().steps, 50);
  EXPECT_EQ(agent.last_stored().obs.size(), 51u * env.layout().obs_dim);
  // Training and self-evaluation episodes, then 6 evaluation episodes before and after each
  // of the 4 epochs.
  EXPECT_EQ(agent.episodes_begun(), 400 + 5 * 6);
}

TEST(TrialRunner, SelfEvaluationEpisodesCanStayOutOfReplay) {
  FakeEnv env;
  FakeAgent agent({}, env.layout());
  RecordingObserver observer;
  ScheduleConfig schedule = SmallSchedule();
  schedule.store_self_evaluation = false;
  RunTrial(env, agent, schedule, 1, observer);
  EXPECT_EQ(agent.stored() + agent.self_evaluations(), 400);
  EXPECT_GT(agent.self_evaluations(), 0);
}

TEST(TrialRunner, SameSeedGivesIdenticalRowsAndAnotherSeedDifferentOnes) {
  auto run = [](uint64_t seed) {
    FakeEnvConfig config;
    config.threshold = 0.3;  // so that random actions succeed sometimes
    FakeEnv env(config);
    FakeAgent agent({}, env.layout());
    RecordingObserver observer;
    RunTrial(env, agent, SmallSchedule(), seed, observer);
    std::vector<float> values;
    for (const auto& row : observer.evaluations) {
      values.insert(values.end(), row.success.begin(), row.success.end());
    }
    for (const auto& c : observer.curriculum) {
      values.insert(values.end(), c.competence.begin(), c.competence.end());
      values.insert(values.end(), c.probability.begin(), c.probability.end());
    }
    return values;
  };
  const std::vector<float> a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
  EXPECT_NE(a, c);
}

TEST(TrialRunner, BalancedEvaluationVisitsEveryModuleAndDistractorsNeverSucceed) {
  FakeEnvConfig config;
  config.modules = {"reach", "distractor", "distractor"};
  config.threshold = 0.5;
  FakeEnv env(config);
  FakeAgent agent({}, env.layout());
  RecordingObserver observer;
  ScheduleConfig schedule = SmallSchedule();
  schedule.eval_episodes = 30;
  RunTrial(env, agent, schedule, 3, observer);
  for (const EvaluationRow& row : observer.evaluations) {
    ASSERT_EQ(row.success.size(), 3u);
    for (float s : row.success) EXPECT_FALSE(std::isnan(s));
    EXPECT_EQ(row.success[1], 0.0f);
    EXPECT_EQ(row.success[2], 0.0f);
    EXPECT_EQ(row.success_achievable, row.success[0]);
  }
}

// The loop wires Act, Step, AchievedGoal and Reward together: a policy that walks the point to
// the goal succeeds on every reach episode, and never on a distractor.
TEST(TrialRunner, AGoalSeekingAgentSucceedsOnReachOnly) {
  FakeEnv env;
  FakeAgentConfig config;
  config.epsilon = 0;
  FakeAgent agent(config, env.layout());
  RecordingObserver observer;
  RunTrial(env, agent, SmallSchedule(), 2, observer);
  for (const EvaluationRow& row : observer.evaluations) {
    EXPECT_EQ(row.success[0], 1.0f);
    EXPECT_EQ(row.success[1], 0.0f);
    EXPECT_EQ(row.success_achievable, 1.0f);
  }
}

// A diverged policy fails its trial with where it happened (an exception the experiment runner
// records), never by aborting the process.
TEST(TrialRunner, ANonFiniteActionFailsTheTrialSayingWhere) {
  FakeEnv env;
  FakeAgentConfig config;
  config.nan_from_act = 10;  // step 10 of the first episode: evaluation episode 0, module 0
  FakeAgent agent(config, env.layout());
  RecordingObserver observer;
  try {
    RunTrial(env, agent, SmallSchedule(), 1, observer);
    FAIL() << "the trial ran through";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("non-finite action from the agent: action[0] = nan"));
    EXPECT_THAT(e.what(), HasSubstr("at step 10 of eval episode 0 (module reach)"));
  }
  EXPECT_TRUE(observer.evaluations.empty());
}

TEST(RunEpisode, StoresPostStepGoalsAndFinalSuccess) {
  FakeEnv env;
  FakeAgent agent({}, env.layout());
  Episode episode;
  RunEpisode(env, agent, 0, ActMode::kExplore, 1, "test", 0, 0, episode);
  const int goal_dim = env.layout().goal_dim();
  ASSERT_EQ(episode.goal.size(), static_cast<size_t>(50 * goal_dim));
  // The goal vector is zero outside the active module's slot.
  for (int t = 0; t < 50; ++t) {
    EXPECT_EQ(episode.goal[t * goal_dim + 2], 0.0f);
    EXPECT_EQ(episode.goal[t * goal_dim + 3], 0.0f);
  }
  const float* last_ag = episode.ag.data() + 50 * env.layout().ag_dim;
  EXPECT_EQ(episode.success, env.Reward(0, last_ag, episode.goal.data() + 49 * goal_dim) == 0.0f);
}

}  // namespace
}  // namespace im3hrl::engine
