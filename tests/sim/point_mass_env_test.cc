#include "sim/point_mass_env.h"

#include <gtest/gtest.h>

namespace im3hrl::sim {
namespace {

TEST(PointMassEnv, LayoutFollowsTheModuleList) {
  PointMassConfig config;
  config.modules = {"reach", "distractor", "distractor"};
  PointMassEnv env(config);
  const engine::EnvLayout& layout = env.layout();
  EXPECT_EQ(layout.obs_dim, 6);
  EXPECT_EQ(layout.ag_dim, 6);
  EXPECT_EQ(layout.goal_dim(), 6);
  EXPECT_EQ(layout.modules[2].name, "distractor2");
  EXPECT_FALSE(layout.modules[1].achievable);
  EXPECT_EQ(layout.goal_offset(2), 4);
}

TEST(PointMassEnv, RewardBoundaryIsInclusive) {
  PointMassEnv env(PointMassConfig{});
  const float goal[2] = {0.0f, 0.0f};
  const float inside[4] = {0.0499f, 0.0f, 3.0f, 0.0f};
  const float outside[4] = {0.0501f, 0.0f, 3.0f, 0.0f};
  EXPECT_EQ(env.Reward(0, inside, goal), 0.0f);
  EXPECT_EQ(env.Reward(0, outside, goal), -1.0f);
  EXPECT_EQ(env.Reward(1, inside, goal), -1.0f);  // the distractor is far away
}

TEST(PointMassEnv, SameStreamGivesTheSameEpisode) {
  PointMassEnv a(PointMassConfig{}), b(PointMassConfig{});
  engine::Rng ra(1, "reset", 4), rb(1, "reset", 4);
  std::vector<float> oa(4), ob(4);
  a.Reset(ra, 0, oa.data());
  b.Reset(rb, 0, ob.data());
  const float action[2] = {0.3f, -1.0f};
  for (int t = 0; t < 20; ++t) {
    a.Step(action, oa.data());
    b.Step(action, ob.data());
  }
  EXPECT_EQ(oa, ob);
}

TEST(PointMassEnv, PerturbationShiftsOnlyTheChosenObjectFromItsEpisode) {
  PointMassConfig config;
  PerturbationConfig p;
  p.at_episode = 10;
  p.object = "point";
  p.shift = {0.05, 0.0, 0.0};
  config.perturbation = {p};
  PointMassEnv perturbed(config), clean(PointMassConfig{});
  for (int64_t episode : {9, 10}) {
    engine::Rng r1(1, "reset", 0), r2(1, "reset", 0);
    std::vector<float> o1(4), o2(4);
    perturbed.Reset(r1, episode, o1.data());
    clean.Reset(r2, episode, o2.data());
    EXPECT_NEAR(o1[0] - o2[0], episode >= 10 ? 0.05 : 0.0, 1e-6);
    EXPECT_EQ(o1[1], o2[1]);
    EXPECT_EQ(o1[2], o2[2]);
  }
}

}  // namespace
}  // namespace im3hrl::sim
