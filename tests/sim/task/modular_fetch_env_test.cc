#include "sim/task/modular_fetch_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sim/task/placements.h"

namespace im3hrl::sim::task {
namespace {

const std::vector<std::string> kEight = {"reach",      "push",       "pick_place", "stack",
                                         "distractor", "distractor", "distractor", "distractor"};

ModularFetchEnvConfig Config(const std::vector<std::string>& modules) {
  ModularFetchEnvConfig config;
  config.task.modules = modules;
  return config;
}

// Runs `steps` random-action steps from a reset with stream (seed, "test", index).
std::vector<float> Episode(ModularFetchEnv& env, uint64_t seed, int64_t training_episode,
                           int steps) {
  const int d = env.layout().obs_dim;
  std::vector<float> trajectory(static_cast<size_t>(steps + 1) * d);
  engine::Rng reset(seed, "test.reset"), act(seed, "test.act");
  env.Reset(reset, training_episode, trajectory.data());
  for (int t = 0; t < steps; ++t) {
    float a[4];
    for (float& v : a) v = static_cast<float>(act.Uniform(-1, 1));
    env.Step(a, trajectory.data() + (t + 1) * d);
  }
  return trajectory;
}

// Reset draws the cubes' places first, from the one sampler the arm tools use too.
TEST(ModularFetchEnv, ResetPlacesTheCubesWhereTheSharedSamplerDoes) {
  ModularFetchEnv env(Config({"reach", "push", "pick_place", "stack"}));
  std::vector<float> obs(env.layout().obs_dim);
  engine::Rng reset(6, "reset"), same(6, "reset");
  env.Reset(reset, 0, obs.data());
  const std::vector<arm::CubePlacement> placements = SampleCubePlacements(
      env.arm().initial_grip_position(), 2, ModularFetchConfig{}.object_range_m,
      ModularFetchConfig{}.min_separation_m, same);
  for (int cube = 0; cube < 2; ++cube) {
    EXPECT_EQ(obs[env.task().obs_object(cube)], static_cast<float>(placements[cube].x_m));
    EXPECT_EQ(obs[env.task().obs_object(cube) + 1], static_cast<float>(placements[cube].y_m));
  }
}

TEST(ModularFetchEnv, InitialGripAndCubesMatchTheReference) {
  ModularFetchEnv env(Config({"reach", "push", "pick_place", "stack"}));
  const Eigen::Vector3d g0 = env.task().g0();
  EXPECT_NEAR(g0.x(), 1.3419, 0.003);  // reference Q16: the 200-substep settle
  EXPECT_NEAR(g0.y(), 0.7491, 0.003);
  EXPECT_NEAR(g0.z(), 0.5347, 0.003);
  std::vector<float> obs(env.layout().obs_dim);
  engine::Rng rng(1, "reset");
  env.Reset(rng, 0, obs.data());
  EXPECT_NEAR(obs[0], g0.x(), 1e-4);
  for (int cube = 0; cube < 2; ++cube) {
    const float* p = obs.data() + 3 + 3 * cube;
    EXPECT_NEAR(p[2], 0.425, 0.002);  // resting on the table
    EXPECT_LE(std::abs(p[0] - g0.x()), 0.15 + 1e-6);
    EXPECT_GE(std::hypot(p[0] - g0.x(), p[1] - g0.y()), 0.1 - 1e-6);
  }
}

TEST(ModularFetchEnv, SameStreamGivesTheSameEpisodeBitForBitAndAnotherADifferentOne) {
  ModularFetchEnv a(Config(kEight)), b(Config(kEight));
  const std::vector<float> x = Episode(a, 3, 0, 30), y = Episode(b, 3, 0, 30);
  const std::vector<float> again = Episode(a, 3, 0, 30), other = Episode(a, 4, 0, 30);
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(x.data(), again.data(), x.size() * sizeof(float)));
  EXPECT_NE(x, other);
}

TEST(ModularFetchEnv, PerturbationChangesOnlyCubeTwosPerceivedPositionFromItsEpisode) {
  ModularFetchEnvConfig config = Config({"reach", "push", "pick_place", "stack"});
  PerturbationConfig p;
  p.at_episode = 100;
  p.object = "cube2";
  p.shift = {0.05, 0.0, 0.0};
  config.task.perturbation = {p};
  ModularFetchEnv perturbed(config), clean(Config({"reach", "push", "pick_place", "stack"}));
  for (int64_t episode : {99, 100}) {
    const std::vector<float> a = Episode(perturbed, 5, episode, 20);
    const std::vector<float> b = Episode(clean, 5, episode, 20);
    for (size_t i = 0; i < a.size(); ++i) {
      const int slot = static_cast<int>(i % 55);
      const bool shifted = episode >= 100 && (slot == 6 || slot == 15);  // cube 2 x, abs and rel
      EXPECT_NEAR(a[i] - b[i], shifted ? 0.05 : 0.0, 1e-6) << "slot " << slot;
    }
  }
}

// Distractor goals lie near g0 while the distractors random-walk at x ≈ 1.8–2.0: whatever the
// policy does (here uniform random actions), no distractor module is ever achieved.
TEST(ModularFetchEnv, DistractorGoalsAreNeverAchievedOverAThousandRandomEpisodes) {
  ModularFetchEnv env(Config(kEight));
  const engine::EnvLayout& layout = env.layout();
  std::vector<float> obs(layout.obs_dim), ag(layout.ag_dim), goal(3);
  int achieved = 0, checks = 0;
  for (int episode = 0; episode < 1000; ++episode) {
    engine::Rng reset(7, "reset", episode), act(7, "act", episode), goals(7, "goal", episode);
    env.Reset(reset, episode, obs.data());
    std::vector<std::vector<float>> distractor_goals;
    for (int m = 4; m < 8; ++m) {
      env.SampleGoal(m, goals, goal.data());
      distractor_goals.push_back(goal);
    }
    for (int t = 0; t < 50; ++t) {
      float a[4];
      for (float& v : a) v = static_cast<float>(act.Uniform(-1, 1));
      env.Step(a, obs.data());
      env.AchievedGoal(obs.data(), ag.data());
      for (int m = 4; m < 8; ++m) {
        achieved += env.Reward(m, ag.data(), distractor_goals[m - 4].data()) == 0.0f;
        ++checks;
      }
    }
  }
  EXPECT_EQ(checks, 1000 * 50 * 4);
  EXPECT_EQ(achieved, 0);
}

// The goal map f of each module (AchievedGoal, a pure function of the observation, which FGRS
// applies to imagined observations) gives on real states what the simulator holds: the grip
// position for Reach, the cube positions for the cube modules, cube 1 and the grip for Stack.
TEST(ModularFetchEnv, AchievedGoalOfObservationsIsTheSimulatedState) {
  ModularFetchEnv env(Config({"reach", "push", "pick_place", "stack"}));
  const engine::EnvLayout& layout = env.layout();
  std::vector<float> obs(layout.obs_dim), ag(layout.ag_dim);
  engine::Rng reset(3, "test.reset"), act(3, "test.act");
  env.Reset(reset, 0, obs.data());
  for (int t = 0; t < 30; ++t) {
    float a[4];
    for (float& v : a) v = static_cast<float>(act.Uniform(-1, 1));
    env.Step(a, obs.data());
    env.AchievedGoal(obs.data(), ag.data());
    const arm::ArmObservation& truth = env.state().observation;
    const arm::Vec3d expected[4] = {truth.grip_position_m, truth.cubes[0].position_m,
                                    truth.cubes[0].position_m, truth.cubes[0].position_m};
    for (int m = 0; m < 4; ++m) {
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(ag[layout.modules[m].ag_offset + d], expected[m][d], 1e-6) << m << " " << t;
      }
    }
    for (int d = 0; d < 3; ++d) {  // Stack's second part: the grip, for the clearance rule
      EXPECT_NEAR(ag[layout.modules[3].ag_offset + 3 + d], truth.grip_position_m[d], 1e-6);
    }
  }
}

}  // namespace
}  // namespace im3hrl::sim::task
