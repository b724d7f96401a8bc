// The scripted experts on the Modular Goal Fetch Arm, through the trial loop's RunEpisode (the
// same episodes an evaluation runs). A seeded sample of 40 episodes per module with a 90 %
// bar keeps the test fast; the acceptance figure (≥ 95 % over 200 episodes per module) is
// measured by `im3hrl experts --episodes 200` and recorded in docs/modular-fetch-arm.md.
#include "sim/task/fetch_experts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/check.h"
#include "engine/core/episode.h"
#include "engine/run/trial_runner.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::sim::task {
namespace {

constexpr int kEpisodes = 40;
constexpr int kRequired = 36;  // 90 %

ModularFetchEnvConfig Config(int distractors) {
  ModularFetchEnvConfig config;
  config.task.modules = {"reach", "push", "pick_place", "stack"};
  config.task.modules.insert(config.task.modules.end(), distractors, "distractor");
  return config;
}

int Successes(ModularFetchEnv& env, FetchExpert& expert, int module, uint64_t seed) {
  engine::Episode episode;
  int wins = 0;
  for (int i = 0; i < kEpisodes; ++i) {
    engine::RunEpisode(env, expert, module, engine::ActMode::kExploit, seed, "test", i, 0, episode);
    wins += episode.success ? 1 : 0;
  }
  return wins;
}

TEST(FetchExpert, SucceedsOnEveryAchievableModuleWithinTheEpisode) {
  ModularFetchEnv env(Config(0));
  FetchExpert expert({}, env);
  for (int m = 0; m < env.layout().num_modules(); ++m) {
    const int wins = Successes(env, expert, m, 11);
    EXPECT_GE(wins, kRequired) << env.layout().modules[m].name << ": " << wins << "/" << kEpisodes;
  }
}

TEST(FetchExpert, StackReleasesTheCubeOnCubeTwoAndBacksAway) {
  ModularFetchEnv env(Config(0));
  FetchExpert expert({}, env);
  engine::Episode episode;
  engine::RunEpisode(env, expert, 3, engine::ActMode::kExploit, 5, "test", 0, 0, episode);
  ASSERT_TRUE(episode.success);
  EXPECT_EQ(expert.phase(), FetchExpert::Phase::kRetreat);
  const arm::ArmObservation& scene = env.state().observation;
  const arm::Vec3d& top = scene.cubes[0].position_m;
  const arm::Vec3d& bottom = scene.cubes[1].position_m;
  EXPECT_LT(std::hypot(top[0] - bottom[0], top[1] - bottom[1]), 0.01);
  EXPECT_NEAR(top[2] - bottom[2], 0.05, 0.003);  // resting on it
  EXPECT_GT(scene.finger_opening_m(), 0.06);     // let go
  EXPECT_GT(scene.grip_position_m[2] - top[2], 0.06);
}

TEST(FetchExpert, HoldsStillOnDistractorModulesWhichItNeverAchieves) {
  ModularFetchEnv env(Config(4));
  FetchExpert expert({}, env);
  engine::Episode episode;
  for (int m = 4; m < 8; ++m) {
    EXPECT_EQ(expert.skill(m), FetchExpert::Skill::kIdle);
    engine::RunEpisode(env, expert, m, engine::ActMode::kExploit, 3, "test", m, 0, episode);
    EXPECT_FALSE(episode.success);
    for (float a : episode.actions) ASSERT_EQ(a, 0.0f);
  }
}

TEST(FetchExpert, SameEpisodeTwiceGivesTheSameActions) {
  ModularFetchEnv env(Config(0));
  FetchExpert expert({}, env);
  engine::Episode first, second;
  engine::RunEpisode(env, expert, 3, engine::ActMode::kExploit, 9, "test", 1, 0, first);
  engine::RunEpisode(env, expert, 0, engine::ActMode::kExploit, 9, "test", 2, 0, second);
  engine::RunEpisode(env, expert, 3, engine::ActMode::kExploit, 9, "test", 1, 0, second);
  EXPECT_EQ(first.actions, second.actions);  // BeginEpisode resets the phase machine
}

// The v3 variant (the perturbation study): its modules map to skills (docs/modular-fetch-arm.md).
TEST(FetchExpert, KnowsTheV3Modules) {
  ModularFetchEnvConfig config;
  config.task.variant = sim::task::Variant::kV3;
  config.task.modules = {"reach", "push", "pick_place_above", "push_cube3"};
  ModularFetchEnv env(config);
  FetchExpert expert({}, env);
  EXPECT_EQ(expert.skill(0), FetchExpert::Skill::kReach);
  EXPECT_EQ(expert.skill(2), FetchExpert::Skill::kCarry);
  EXPECT_EQ(expert.skill(3), FetchExpert::Skill::kCarry);
}

TEST(FetchExpert, RejectsBadConfig) {
  FetchExpertConfig config;
  config.gain = 0;
  EXPECT_THROW(config.Validate(), engine::ConfigError);
  config = {};
  config.retreat_m = 0.05;  // would leave the grip within Stack's 6 cm clearance
  EXPECT_THROW(config.Validate(), engine::ConfigError);
}

}  // namespace
}  // namespace im3hrl::sim::task
