#include "algorithms/agents/curious_agent.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "engine/run/trial_checkpoint.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"
#include "tests/algorithms/temp_h5_file.h"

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

// A checkpoint taken between rollout calls: an agent built from the same config and loaded from
// it goes on exactly as the saved one (metrics, curriculum, actions), where a fresh one does not.
TEST(CuriousAgent, ALoadedCheckpointContinuesBitIdentically) {
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = Schedule(1);
  schedule.updates = 5;
  CuriousConfig config = SmallCurious();
  config.replay.buffer_transitions = 400;  // 20 episodes per buffer: evictions within the test
  CuriousAgent saved(config, {env, schedule, 1});
  for (int64_t call = 0; call < 12; ++call) RunCall(env, saved, schedule, call);
  TempFile file;
  SaveTo(engine::h5::CreateGroup(file.get(), "agent").get(), saved);
  file.Reopen();
  CuriousAgent loaded(config, {env, schedule, 1}), fresh(config, {env, schedule, 1});
  LoadFrom(engine::h5::OpenGroup(file.get(), "agent").get(), loaded);
  bool fresh_differs = false;
  for (int64_t call = 12; call < 16; ++call) {
    const std::vector<float> want = RunCall(env, saved, schedule, call);
    EXPECT_TRUE(SameBits(RunCall(env, loaded, schedule, call), want)) << "call " << call;
    fresh_differs |= !SameBits(RunCall(env, fresh, schedule, call), want);
    EXPECT_EQ(loaded.Curriculum().probability, saved.Curriculum().probability);
  }
  EXPECT_TRUE(fresh_differs) << "the test cannot tell a loaded agent from a fresh one";
  std::vector<float> obs(env.layout().obs_dim, 0.2f), goal(env.layout().goal_dim(), 0.1f);
  float a[2], b[2];
  engine::Rng ra(3, "act"), rb(3, "act");
  saved.Act(0, obs.data(), 1, goal.data(), engine::ActMode::kExplore, ra, a);
  loaded.Act(0, obs.data(), 1, goal.data(), engine::ActMode::kExplore, rb, b);
  EXPECT_EQ(std::memcmp(a, b, sizeof(a)), 0);
}

// A trial checkpoint (engine/run/trial_checkpoint.h) keeps the replay's episode blocks as files
// beside it, reads back through them, and drops them once the trial's finished checkpoint
// (rows only) replaces it.
TEST(CuriousAgent, ATrialCheckpointKeepsItsEpisodeBlocksBesideItUntilTheTrialIsDone) {
  namespace fs = std::filesystem;
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = Schedule(1);
  schedule.updates = 2;
  CuriousAgent saved(SmallCurious(), {env, schedule, 1});
  for (int64_t call = 0; call < 3; ++call) RunCall(env, saved, schedule, call);
  const fs::path dir =
      fs::temp_directory_path() / ("im3hrl_trial_ckpt_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "trial_0.h5").string();
  const engine::CheckpointIdentity identity{"spec", "build", "CURIOUS", 1, ""};
  engine::TrialCheckpoint running;
  running.progress.next_epoch = 1;
  engine::WriteTrialCheckpoint(path, identity, running, &saved);
  ASSERT_TRUE(fs::exists(dir / "trial_0.store"));
  EXPECT_FALSE(fs::is_empty(dir / "trial_0.store"));
  EXPECT_GT(saved.replay().store().external_blocks_written(), 0);
  CuriousAgent loaded(SmallCurious(), {env, schedule, 1});
  engine::ReadTrialCheckpoint(path, identity, &loaded);
  EXPECT_TRUE(SameBits(RunCall(env, loaded, schedule, 3), RunCall(env, saved, schedule, 3)));
  engine::TrialCheckpoint done;
  done.complete = true;
  engine::WriteTrialCheckpoint(path, identity, done, nullptr);
  EXPECT_FALSE(fs::exists(dir / "trial_0.store"));
  fs::remove_all(dir);
}

TEST(CuriousAgent, ExplorationNoiseStaysInTheActionBoxAndExploitIsDeterministic) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = Schedule(1);
  CuriousAgent agent(SmallCurious(), {env, schedule, 1});
  std::vector<float> obs(env.layout().obs_dim, 0.1f), goal(env.layout().goal_dim(), 0.0f);
  float a[2], b[2];
  engine::Rng r1(1, "act"), r2(2, "act");
  agent.Act(0, obs.data(), 0, goal.data(), engine::ActMode::kExploit, r1, a);
  agent.Act(0, obs.data(), 0, goal.data(), engine::ActMode::kExploit, r2, b);
  EXPECT_EQ(a[0], b[0]);
  EXPECT_EQ(a[1], b[1]);
  bool differs = false;
  for (int i = 0; i < 200; ++i) {
    agent.Act(0, obs.data(), 0, goal.data(), engine::ActMode::kExplore, r1, b);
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
