// Behaviour of the Simbody Fetch arm against the reference arm (MuJoCo 2.2.2 running the
// Gymnasium-Robotics PickAndPlace XML, docs/physics.md, re-measured with
// tests/bench/fetch_mujoco_bench --trace), and the state/determinism contract of FetchArm.
#include "sim/arm/fetch_arm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/rng.h"
#include "sim/tools/scripted.h"

namespace im3hrl::sim::arm {
namespace {

const std::vector<CubePlacement> kPlacements = {{1.25, 0.62, 0}, {1.45, 0.88, 0}};

double Norm(const Vec3d& a, const Vec3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

FetchArm& SharedArm() {
  static FetchArm arm;  // built once: the model and its setup settle are immutable
  return arm;
}

TEST(FetchArmTest, SetupSettleReachesTheReferenceInitialGripPosition) {
  // MuJoCo 2.2.2, PickAndPlace-v4 after _env_setup: (1.34195502, 0.74910050, 0.53470695).
  const Vec3d& g0 = SharedArm().initial_grip_position();
  EXPECT_NEAR(g0[0], 1.34195502, 5e-4);
  EXPECT_NEAR(g0[1], 0.74910050, 5e-4);
  EXPECT_NEAR(g0[2], 0.53470695, 5e-4);
}

TEST(FetchArmTest, ResetPlacesCubesAtRestOnTheTable) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  ASSERT_EQ(s.observation.cubes.size(), 2u);
  EXPECT_NEAR(arm.cube_rest_height_m(), 0.425, 2e-4);
  const Vec3d start = s.observation.cubes[1].position_m;
  EXPECT_DOUBLE_EQ(start[2], arm.cube_rest_height_m());
  for (int k = 0; k < 25; ++k) arm.Step({0, 0, 0, 0}, s);
  // Placed at the static equilibrium, the cube does not bounce or creep.
  EXPECT_LT(Norm(s.observation.cubes[1].position_m, start), 2e-5);
}

TEST(FetchArmTest, ANonFiniteActionIsRejectedAndTheStateKept) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  const ArmState before = s;
  EXPECT_THROW(arm.Step({0, std::nan(""), 0, 0}, s), std::invalid_argument);
  EXPECT_THROW(arm.Step({0, 0, 0, INFINITY}, s), std::invalid_argument);
  EXPECT_TRUE(s.SameDynamics(before));
}

TEST(FetchArmTest, CubeDroppedOnTableComesToRestAtItsHalfHeight) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  arm.SetCubePose(s, 1, {1.60, 0.95, 0.50}, {1, 0, 0, 0});  // 7.5 cm above its rest height
  Vec3d at_5s{};
  for (int k = 1; k <= 250; ++k) {  // 10 s
    arm.Step({0, 0, 0, 0}, s);
    if (k == 125) at_5s = s.observation.cubes[1].position_m;
  }
  const CubeKinematics& cube = s.observation.cubes[1];
  EXPECT_NEAR(cube.position_m[2], 0.425, 3e-4);  // half size above the top, 0.1 mm sunk
  EXPECT_NEAR(cube.position_m[2], arm.cube_rest_height_m(), 2e-5);
  EXPECT_LT(Norm(cube.position_m, at_5s), 1e-5) << "jitter drift over the last 5 s";
  EXPECT_NEAR(cube.rotation[8], 1.0, 1e-6) << "the cube landed tilted";
  const double speed = std::hypot(cube.velocity_mps[0], cube.velocity_mps[1], cube.velocity_mps[2]);
  EXPECT_LT(speed, 1e-5);
}

TEST(FetchArmTest, CubeOffTheTableEdgeFallsToTheFloor) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  // The modular env's table ends at x = 2.25: this cube overhangs by more than half.
  arm.SetCubePose(s, 1, {2.27, 0.9, arm.cube_rest_height_m()}, {1, 0, 0, 0});
  for (int k = 0; k < 10; ++k) arm.Step({0, 0, 0, 0}, s);
  EXPECT_LT(s.observation.cubes[1].position_m[2], 0.38);
  for (int k = 0; k < 100; ++k) arm.Step({0, 0, 0, 0}, s);
  const CubeKinematics& cube = s.observation.cubes[1];
  EXPECT_GT(cube.position_m[2], 0.02);  // on the floor, on a face or tipped on an edge
  EXPECT_LT(cube.position_m[2], 0.04);
  EXPECT_LT(std::hypot(cube.velocity_mps[0], cube.velocity_mps[1], cube.velocity_mps[2]), 1e-3);
}

TEST(FetchArmTest, FullPlusXActionMovesTheGripperLikeTheReference) {
  // MuJoCo: +0.0282, 0.0316, 0.0307, 0.0300, 0.0283 m for steps 1–5, x = 1.5387 after 10
  // (reach limit). The bounds below are the 0.028–0.032 widened by 2 mm.
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  double x = s.observation.grip_position_m[0];
  for (int k = 1; k <= 10; ++k) {
    arm.Step({1, 0, 0, 0}, s);
    const double dx = s.observation.grip_position_m[0] - x;
    x = s.observation.grip_position_m[0];
    if (k <= 5) {
      EXPECT_GT(dx, 0.026) << "step " << k;
      EXPECT_LT(dx, 0.034) << "step " << k;
    }
  }
  EXPECT_NEAR(x, 1.5387, 0.01);
  EXPECT_NEAR(s.observation.grip_position_m[1], 0.7491, 0.003);
}

TEST(FetchArmTest, GripperSagsUnderZeroActionLikeTheReference) {
  // MuJoCo: −0.19 mm per env step with a = 0 (the re-snapped soft weld holds the weight).
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  const double z0 = s.observation.grip_position_m[2];
  for (int k = 0; k < 5; ++k) arm.Step({0, 0, 0, 0}, s);
  const double sag_per_step = (z0 - s.observation.grip_position_m[2]) / 5;
  EXPECT_GT(sag_per_step, 0.10e-3);
  EXPECT_LT(sag_per_step, 0.30e-3);
}

TEST(FetchArmTest, FingersOpenAndCloseWithinThreeEnvSteps) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  for (int k = 0; k < 3; ++k) arm.Step({0, 0, 0, 1}, s);
  EXPECT_NEAR(s.observation.finger_position_m[0], 0.05, 1.5e-3);
  EXPECT_NEAR(s.observation.finger_position_m[1], 0.05, 1.5e-3);
  EXPECT_NEAR(s.observation.finger_opening_m(), 0.1018, 3e-3);
  for (int k = 0; k < 3; ++k) arm.Step({0, 0, 0, -1}, s);
  EXPECT_LT(s.observation.finger_position_m[0], 2e-3);
  EXPECT_LT(s.observation.finger_position_m[1], 2e-3);
}

TEST(FetchArmTest, JointLimitsHoldWhenPushedInto) {
  FetchArm& arm = SharedArm();
  const std::vector<Action> pushes = {{-1, 0, 0, 0},  {0, 0, 1, 0},  {-1, 0, 1, 0},
                                      {-1, -1, 0, 0}, {1, 1, -1, 0}, {0, 1, 1, 1}};
  double worst_violation = 0;
  double closest_approach = 1e9;  // how near the pushes bring any joint to its limit
  for (const Action& a : pushes) {
    ArmState s = arm.Reset(kPlacements);
    for (int k = 0; k < 30; ++k) {
      arm.Step(a, s);
      for (size_t i = 0; i < s.q.size(); ++i) ASSERT_TRUE(std::isfinite(s.q[i]));
      for (int j = 0; j < 7; ++j) {
        const ArmJointLimit limit = ArmJointLimits()[j];
        if (!limit.limited) continue;
        const double q = s.q[j];
        worst_violation = std::max({worst_violation, limit.lower_rad - q, q - limit.upper_rad});
        closest_approach = std::min({closest_approach, q - limit.lower_rad, limit.upper_rad - q});
      }
      for (double f : s.observation.finger_position_m) {
        EXPECT_GT(f, -0.003);
        EXPECT_LT(f, 0.053);
      }
    }
  }
  EXPECT_LT(closest_approach, 0.01) << "the pushes never reached a limit";
  EXPECT_LT(worst_violation, 0.05) << "rad beyond a joint limit";
}

TEST(FetchArmTest, OutOfRangeActionsAreClipped) {
  FetchArm& arm = SharedArm();
  ArmState a = arm.Reset(kPlacements);
  ArmState b = a;
  arm.Step({5, -3, 0.5, 9}, a);
  arm.Step({1, -1, 0.5, 1}, b);
  EXPECT_TRUE(a.SameDynamics(b));
}

TEST(FetchArmTest, SaveRestoreReproducesATrajectoryBitForBit) {
  FetchArm& arm = SharedArm();
  ArmState s = arm.Reset(kPlacements);
  tools::PickAndHoldController pick(arm.config(), 0, arm.cube_rest_height_m() + 0.1);
  for (int k = 0; k < 30; ++k) arm.Step(pick.Act(s.observation), s);  // fingers closing
  int stuck = 0;
  for (const internal::ContactPairState& p : s.contacts) {
    for (uint8_t x : p.stuck) stuck += x;
  }
  ASSERT_GT(stuck, 8) << "the snapshot should carry friction anchors of the grasp";

  const ArmState saved = s;
  std::vector<Action> actions;
  std::vector<ArmState> first;
  for (int k = 0; k < 25; ++k) {
    actions.push_back(pick.Act(s.observation));
    arm.Step(actions.back(), s);
    first.push_back(s);
  }
  ArmState replay = saved;
  for (int k = 0; k < 25; ++k) {
    arm.Step(actions[k], replay);
    ASSERT_TRUE(replay.SameDynamics(first[k])) << "diverged at step " << k;
    ASSERT_EQ(replay.observation.grip_position_m, first[k].observation.grip_position_m);
  }
}

TEST(FetchArmTest, IndependentArmsAndResetsGiveIdenticalTrajectories) {
  FetchArm other;  // a second model: no state shared with SharedArm()
  ArmState a = SharedArm().Reset(kPlacements);
  ArmState b = other.Reset(kPlacements);
  ASSERT_TRUE(a.SameDynamics(b));
  engine::Rng rng(7, "test.actions");
  for (int k = 0; k < 40; ++k) {
    const Action action = {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1),
                           rng.Uniform(-1, 1)};
    SharedArm().Step(action, a);
    other.Step(action, b);
  }
  EXPECT_TRUE(a.SameDynamics(b));
  // A reset after stepping is the same as the first reset: FetchArm keeps no episode state.
  EXPECT_TRUE(SharedArm().Reset(kPlacements).SameDynamics(other.Reset(kPlacements)));
}

TEST(FetchArmTest, BadConfigNamesTheKey) {
  FetchArmConfig bad;
  bad.num_cubes = -1;
  try {
    FetchArm arm(bad);
    FAIL() << "accepted num_cubes = -1";
  } catch (const engine::ConfigError& e) {
    EXPECT_EQ(e.key(), "num_cubes");
  }
  FetchArmConfig table;
  table.table.half_extent_m = {0.5, 0.5};
  try {
    table.Validate();
    FAIL() << "accepted a 2-entry half extent";
  } catch (const engine::ConfigError& e) {
    EXPECT_EQ(e.key(), "table.half_extent_m");
  }
}

TEST(FetchArmTest, PickAndPlaceTableIsUsable) {
  FetchArmConfig config;
  config.table = TableConfig::PickAndPlace();
  config.num_cubes = 1;
  FetchArm arm(config);
  ArmState s = arm.Reset({{1.25, 0.53, 0}});  // the PnP env's initial object position
  for (int k = 0; k < 10; ++k) arm.Step({0, 0, 0, 0}, s);
  // MuJoCo PnP: height_offset 0.42469975; ours sinks 0.1 mm instead of 0.3 mm.
  EXPECT_NEAR(s.observation.cubes[0].position_m[2], 0.4247, 4e-4);
  EXPECT_NEAR(arm.initial_grip_position()[2], 0.5347, 5e-4);
}

}  // namespace
}  // namespace im3hrl::sim::arm
