#include "sim/tools/scripted.h"

#include <algorithm>
#include <cmath>

namespace im3hrl::sim::tools {

arm::Action Toward(const arm::Vec3d& grip, const arm::Vec3d& target, double fingers,
                   double action_scale_m, double gain) {
  arm::Action a;
  for (int i = 0; i < 3; ++i) {
    a[i] = std::clamp(gain * (target[i] - grip[i]) / action_scale_m, -1.0, 1.0);
  }
  a[3] = fingers;
  return a;
}

double Distance(const arm::Vec3d& a, const arm::Vec3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

double DistanceXY(const arm::Vec3d& a, const arm::Vec3d& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

namespace {

arm::Vec3d Add(const arm::Vec3d& a, const arm::Vec3d& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
arm::Vec3d Sub(const arm::Vec3d& a, const arm::Vec3d& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

// The grip target that moves a held cube from `cube` to `cube_target` (the grasp offset
// stays whatever it is).
arm::Vec3d CarryTarget(const arm::Vec3d& grip, const arm::Vec3d& cube,
                       const arm::Vec3d& cube_target) {
  return Add(grip, Sub(cube_target, cube));
}

// The grasp shared by pick and stack: open 10 cm above the cube, descend until the grip site
// is at its centre, close for 8 env steps (the fingers need ≈ 3).
struct Grasp {
  static constexpr double kHover_m = 0.10;
  static constexpr int kCloseSteps = 8;
};

}  // namespace

// ---- push ----

PushController::PushController(const arm::FetchArmConfig& arm, int cube, const arm::Vec3d& goal_m,
                               int max_push_steps)
    : ScriptedController(arm), cube_(cube), goal_m_(goal_m), max_push_steps_(max_push_steps) {}

arm::Action PushController::Act(const arm::ArmObservation& obs) {
  const arm::Vec3d& grip = obs.grip_position_m;
  const arm::CubeKinematics& ck = obs.cubes[cube_];
  const arm::Vec3d& cube = ck.position_m;
  // A flat pusher on a flat face pushes straight; on a corner it spins the cube. So the push
  // goes in segments along the cube's own horizontal face normals, the larger remaining
  // component first (an L-shaped path for a diagonal goal).
  const double face_x[2] = {ck.rotation[0], ck.rotation[3]};  // cube x axis in the plane
  const double face_y[2] = {-face_x[1], face_x[0]};
  const double dx = goal_m_[0] - cube[0];
  const double dy = goal_m_[1] - cube[1];
  constexpr double kTolerance_m = 0.004;
  // The closed pads reach 1.35–1.5 cm from the grip axis and the cube face 2.5 cm from its
  // centre: contact at 4 cm; start 6.5 cm behind. The pads' lower edges ride on the table
  // (as FetchPush's gripper does): pushed higher than its centre, a cube with μ = 1 tips.
  constexpr double kStandoff_m = 0.065;
  constexpr double kContact_m = 0.04;
  constexpr double kPushDepth_m = 0.01;
  constexpr double kPadsOnTable_m = -0.005;  // grip z relative to the cube centre
  constexpr double kMaxPushAction = 0.4;     // ≤ 12 mm per env step: no kicks
  ++steps_in_phase_;
  auto next = [&](Phase p) {
    phase_ = p;
    steps_in_phase_ = 0;
  };
  if (phase_ == Phase::kAbove && steps_in_phase_ == 1) {
    // A new segment: the face normal with the larger remaining component, signed.
    const double along_x = dx * face_x[0] + dy * face_x[1];
    const double along_y = dx * face_y[0] + dy * face_y[1];
    const bool use_x = std::abs(along_x) >= std::abs(along_y);
    const double sign = (use_x ? along_x : along_y) >= 0 ? 1.0 : -1.0;
    ux_ = sign * (use_x ? face_x[0] : face_y[0]);
    uy_ = sign * (use_x ? face_x[1] : face_y[1]);
    ++segments_;
  }
  const double remaining = dx * ux_ + dy * uy_;  // still to go along this segment
  const arm::Vec3d behind = {cube[0] - ux_ * kStandoff_m, cube[1] - uy_ * kStandoff_m, 0};
  switch (phase_) {
    case Phase::kAbove: {
      const arm::Vec3d target = {behind[0], behind[1], cube[2] + 0.08};
      if (Distance(grip, target) < 0.01 || steps_in_phase_ > 40) next(Phase::kDescend);
      return Toward(grip, target, kClose);
    }
    case Phase::kDescend: {
      const arm::Vec3d target = {behind[0], behind[1], cube[2] + kPadsOnTable_m};
      if (std::abs(grip[2] - target[2]) < 0.004 || steps_in_phase_ > 30) next(Phase::kPush);
      return Toward(grip, target, kClose);
    }
    case Phase::kPush: {
      if (remaining < kTolerance_m || steps_in_phase_ > max_push_steps_) {
        next(Phase::kRetreat);
        retreat_m_ = {grip[0] - ux_ * 0.02, grip[1] - uy_ * 0.02, grip[2] + 0.08};
        return {0, 0, 0, kClose};
      }
      // Stay on the line through the cube's centre; press forward only while on it.
      const double rx = grip[0] - cube[0], ry = grip[1] - cube[1];
      const double along = rx * ux_ + ry * uy_;
      const double across = -rx * uy_ + ry * ux_;
      const double depth = std::abs(across) < 0.006 ? std::min(kPushDepth_m, remaining) : -0.005;
      const double a_along = std::clamp((-(kContact_m - depth) - along) / action_scale_m(),
                                        -kMaxPushAction, kMaxPushAction);
      const double a_across = std::clamp(-across / action_scale_m(), -1.0, 1.0);
      return {a_along * ux_ - a_across * uy_, a_along * uy_ + a_across * ux_,
              std::clamp((cube[2] + kPadsOnTable_m - grip[2]) / action_scale_m(), -1.0, 1.0),
              kClose};
    }
    case Phase::kRetreat:
      if (Distance(grip, retreat_m_) < 0.01 || steps_in_phase_ > 20) {
        const bool more = std::hypot(dx, dy) > kTolerance_m && segments_ < kMaxSegments;
        next(more ? Phase::kAbove : Phase::kDone);
      }
      return Toward(grip, retreat_m_, kClose);
    case Phase::kDone:
      break;
  }
  return {0, 0, 0, 0};
}

// ---- pick and hold ----

PickAndHoldController::PickAndHoldController(const arm::FetchArmConfig& arm, int cube,
                                             double hold_z_m, int hold_steps)
    : ScriptedController(arm), cube_(cube), hold_z_m_(hold_z_m), hold_steps_(hold_steps) {}

arm::Action PickAndHoldController::Act(const arm::ArmObservation& obs) {
  const arm::Vec3d& grip = obs.grip_position_m;
  const arm::Vec3d& cube = obs.cubes[cube_].position_m;
  ++steps_in_phase_;
  auto next = [&](Phase p) {
    phase_ = p;
    steps_in_phase_ = 0;
  };
  switch (phase_) {
    case Phase::kAbove: {
      const arm::Vec3d target = {cube[0], cube[1], cube[2] + Grasp::kHover_m};
      if ((Distance(grip, target) < 0.01 && obs.finger_opening_m() > 0.09) ||
          steps_in_phase_ > 40) {
        next(Phase::kDescend);
      }
      return Toward(grip, target, kOpen);
    }
    case Phase::kDescend:
      if (Distance(grip, cube) < 0.004 || steps_in_phase_ > 30) next(Phase::kClose);
      return Toward(grip, cube, kOpen);
    case Phase::kClose:
      if (steps_in_phase_ >= Grasp::kCloseSteps) {
        next(Phase::kLift);
        hold_grip_m_ = CarryTarget(grip, cube, {cube[0], cube[1], hold_z_m_});
      }
      return Toward(grip, cube, kClose);
    case Phase::kLift:
      if (std::abs(cube[2] - hold_z_m_) < 0.003 || steps_in_phase_ > 30) next(Phase::kHold);
      return Toward(grip, hold_grip_m_, kClose);
    case Phase::kHold:
      if (steps_in_phase_ >= hold_steps_) next(Phase::kDone);
      return Toward(grip, hold_grip_m_, kClose);
    case Phase::kDone:
      break;
  }
  return {0, 0, 0, kClose};
}

// ---- stack ----

StackController::StackController(const arm::FetchArmConfig& arm, int top, int bottom,
                                 int observe_steps)
    : ScriptedController(arm), top_(top), bottom_(bottom), observe_steps_(observe_steps) {}

arm::Action StackController::Act(const arm::ArmObservation& obs) {
  const arm::Vec3d& grip = obs.grip_position_m;
  const arm::Vec3d& a = obs.cubes[top_].position_m;
  const arm::Vec3d& b = obs.cubes[bottom_].position_m;
  ++steps_in_phase_;
  auto next = [&](Phase p) {
    phase_ = p;
    steps_in_phase_ = 0;
  };
  const double carry_z = b[2] + 0.09;  // A's centre 9 cm above B's: 4 cm clearance
  switch (phase_) {
    case Phase::kAbove: {
      const arm::Vec3d target = {a[0], a[1], a[2] + Grasp::kHover_m};
      if ((Distance(grip, target) < 0.01 && obs.finger_opening_m() > 0.09) ||
          steps_in_phase_ > 40) {
        next(Phase::kDescend);
      }
      return Toward(grip, target, kOpen);
    }
    case Phase::kDescend:
      if (Distance(grip, a) < 0.004 || steps_in_phase_ > 30) next(Phase::kClose);
      return Toward(grip, a, kOpen);
    case Phase::kClose:
      if (steps_in_phase_ >= Grasp::kCloseSteps) next(Phase::kLift);
      return Toward(grip, a, kClose);
    case Phase::kLift:
      if (a[2] > carry_z - 0.01 || steps_in_phase_ > 30) next(Phase::kCarry);
      return Toward(grip, CarryTarget(grip, a, {a[0], a[1], carry_z}), kClose);
    case Phase::kCarry:
      if (DistanceXY(a, b) < 0.003 || steps_in_phase_ > 40) next(Phase::kLower);
      return Toward(grip, CarryTarget(grip, a, {b[0], b[1], carry_z}), kClose);
    case Phase::kLower: {
      const arm::Vec3d placed = {b[0], b[1], b[2] + cube_size_m() + 0.001};
      if ((a[2] < placed[2] + 0.001 && DistanceXY(a, b) < 0.003) || steps_in_phase_ > 40) {
        next(Phase::kRelease);
      }
      return Toward(grip, CarryTarget(grip, a, placed), kClose);
    }
    case Phase::kRelease:
      if (steps_in_phase_ >= Grasp::kCloseSteps) {
        next(Phase::kRetreat);
        retreat_m_ = {grip[0], grip[1], grip[2] + 0.10};
      }
      return {0, 0, 0, kOpen};
    case Phase::kRetreat:
      if (Distance(grip, retreat_m_) < 0.01 || steps_in_phase_ > 20) next(Phase::kObserve);
      return Toward(grip, retreat_m_, kOpen);
    case Phase::kObserve:
      if (steps_in_phase_ >= observe_steps_) next(Phase::kDone);
      return {0, 0, 0, 0};
    case Phase::kDone:
      break;
  }
  return {0, 0, 0, 0};
}

}  // namespace im3hrl::sim::tools
