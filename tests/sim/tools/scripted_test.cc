// The scripted controllers over 50 seeded placements each, drawn from the Modular Goal Fetch
// Arm's reset distribution (two cubes at g0 + U(±0.15)², ≥ 0.1 m from g0 and each other).
// These are the proof that the physics supports every module: pushing, lifting and stacking.
#include "sim/tools/scripted.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/core/rng.h"
#include "sim/arm/fetch_arm.h"
#include "sim/task/placements.h"

namespace im3hrl::sim::tools {
namespace {

constexpr int kEpisodes = 50;
constexpr int kRequired = 48;  // ≥ 95 %

double TiltDeg(const arm::CubeKinematics& c) {
  return std::acos(std::min(1.0, std::abs(c.rotation[8]))) * 180 / M_PI;
}

arm::FetchArm& Arm() {
  static arm::FetchArm arm;
  return arm;
}

arm::ArmState Placed(int episode) {
  engine::Rng rng(1, "test.placements", episode);
  return Arm().Reset(task::SampleCubePlacements(Arm().initial_grip_position(), 2, 0.15, 0.1, rng));
}

// The shared action rule: metres of error over the action scale, times the gain, clipped.
TEST(ScriptedTest, TowardScalesTheErrorByTheActionScaleAndClips) {
  const arm::Action a = Toward({1, 1, 1}, {1.01, 0.9, 1}, kClose, 0.05);
  EXPECT_NEAR(a[0], 0.2, 1e-12);
  EXPECT_EQ(a[1], -1.0);
  EXPECT_EQ(a[2], 0.0);
  EXPECT_EQ(a[3], kClose);
  EXPECT_NEAR(Toward({1, 1, 1}, {1.01, 1, 1}, kOpen, 0.05, 1.5)[0], 0.3, 1e-12);
  EXPECT_NEAR(Toward({1, 1, 1}, {1.01, 1, 1}, kOpen, 0.1)[0], 0.1, 1e-12);
}

void Report(const char* task, int successes) {
  std::cout << "EVAL scripted_" << task << " success=" << double(successes) / kEpisodes
            << " episodes=" << kEpisodes << "\n";
}

// Push cube0 10 cm in a seeded direction (SamplePushGoal: reachable, path clear of cube1).
// Success: the cube ends within 1.5 cm of the goal, upright (< 5°) and on the table (z within
// 2 mm of its rest height, never lifted by more than 5 mm).
TEST(ScriptedTest, PushMovesACube10cmAcrossTheTable) {
  arm::FetchArm& arm = Arm();
  const double rest = arm.cube_rest_height_m();
  int successes = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    arm::ArmState s = Placed(e);
    engine::Rng directions(1, "test.push_direction", e);
    const arm::Vec3d goal = task::SamplePushGoal(s.observation, 0, directions);
    PushController push(arm.config(), 0, goal);
    double highest = 0;
    for (int k = 0; k < 400 && !push.done(); ++k) {
      arm.Step(push.Act(s.observation), s);
      highest = std::max(highest, s.observation.cubes[0].position_m[2]);
    }
    const arm::CubeKinematics& cube = s.observation.cubes[0];
    const bool ok = push.done() && DistanceXY(cube.position_m, goal) < 0.015 &&
                    std::abs(cube.position_m[2] - rest) < 0.002 && highest < rest + 0.005 &&
                    TiltDeg(cube) < 5;
    successes += ok;
    if (!ok) {
      std::cout << "failed push episode " << e << ": error " << DistanceXY(cube.position_m, goal)
                << " m, z " << cube.position_m[2] << "\n";
    }
  }
  Report("push", successes);
  EXPECT_GE(successes, kRequired);
}

// Success: through all 50 hold steps (2 s) the cube's centre stays within 1 cm of 10 cm above
// its rest height, and it moves less than 2 mm relative to the grip (no slip).
TEST(ScriptedTest, PickLiftsACubeAndHoldsIt10cmAboveTheTableFor2s) {
  arm::FetchArm& arm = Arm();
  const double hold_z = arm.cube_rest_height_m() + 0.10;
  int successes = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    arm::ArmState s = Placed(e);
    PickAndHoldController pick(arm.config(), 0, hold_z, 50);
    int hold_steps = 0;
    double worst_height_error = 0, worst_slip = 0;
    arm::Vec3d grasp_offset{};
    for (int k = 0; k < 400 && !pick.done(); ++k) {
      arm.Step(pick.Act(s.observation), s);
      if (pick.phase() != PickAndHoldController::Phase::kHold &&
          pick.phase() != PickAndHoldController::Phase::kDone) {
        continue;
      }
      const arm::Vec3d& cube = s.observation.cubes[0].position_m;
      const arm::Vec3d& grip = s.observation.grip_position_m;
      const arm::Vec3d offset = {cube[0] - grip[0], cube[1] - grip[1], cube[2] - grip[2]};
      if (hold_steps++ == 0) grasp_offset = offset;
      worst_height_error = std::max(worst_height_error, std::abs(cube[2] - hold_z));
      worst_slip = std::max(worst_slip, Distance(offset, grasp_offset));
    }
    const bool ok =
        pick.done() && hold_steps >= 50 && worst_height_error < 0.01 && worst_slip < 0.002;
    successes += ok;
    if (!ok) {
      std::cout << "failed pick episode " << e << ": held " << hold_steps << " steps, height error "
                << worst_height_error << ", slip " << worst_slip << "\n";
    }
  }
  Report("pick_and_hold", successes);
  EXPECT_GE(successes, kRequired);
}

// Success (docs/physics.md): cube0 moved < 2 mm before the grasp; it was lifted; it was
// released within 1 cm (xy) and 3 mm (z) of resting centred on cube1; during the 2 s after the
// retreat it moved < 1 mm relative to cube1, stayed tilted < 2° and ended slower than 1 cm/s.
TEST(ScriptedTest, StackPlacesACubeOnAnotherWhereItStaysAfterRelease) {
  arm::FetchArm& arm = Arm();
  const double rest = arm.cube_rest_height_m();
  int successes = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    arm::ArmState s = Placed(e);
    const arm::Vec3d a_start = s.observation.cubes[0].position_m;
    StackController stack(arm.config(), 0, 1, 50);
    double moved_before_grasp = 0, lift = 0, drift = 0, tilt = 0;
    arm::Vec3d relative0{};
    int observed = 0;
    for (int k = 0; k < 600 && !stack.done(); ++k) {
      const StackController::Phase phase = stack.phase();
      arm.Step(stack.Act(s.observation), s);
      const arm::CubeKinematics& a = s.observation.cubes[0];
      const arm::CubeKinematics& b = s.observation.cubes[1];
      if (phase == StackController::Phase::kAbove || phase == StackController::Phase::kDescend) {
        moved_before_grasp = std::max(moved_before_grasp, Distance(a.position_m, a_start));
      }
      lift = std::max(lift, a.position_m[2] - rest);
      if (stack.phase() == StackController::Phase::kObserve) {
        const arm::Vec3d rel = {a.position_m[0] - b.position_m[0],
                                a.position_m[1] - b.position_m[1],
                                a.position_m[2] - b.position_m[2]};
        if (observed++ == 0) relative0 = rel;
        drift = std::max(drift, Distance(rel, relative0));
        tilt = std::max(tilt, TiltDeg(a));
      }
    }
    const arm::CubeKinematics& a = s.observation.cubes[0];
    const arm::Vec3d& b = s.observation.cubes[1].position_m;
    const double speed = std::hypot(a.velocity_mps[0], a.velocity_mps[1], a.velocity_mps[2]);
    const bool ok = stack.done() && observed >= 50 && moved_before_grasp < 0.002 && lift > 0.05 &&
                    DistanceXY(a.position_m, b) < 0.01 &&
                    std::abs(a.position_m[2] - b[2] - 0.05) < 0.003 && drift < 0.001 && tilt < 2 &&
                    speed < 0.01;
    successes += ok;
    if (!ok) {
      std::cout << "failed stack episode " << e << ": placed " << DistanceXY(a.position_m, b)
                << " m off, drift " << drift << ", tilt " << tilt << "\n";
    }
  }
  Report("stack", successes);
  EXPECT_GE(successes, kRequired);
}

}  // namespace
}  // namespace im3hrl::sim::tools
