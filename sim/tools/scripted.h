// sim/tools/scripted.h — scripted controllers for the Fetch arm: push, pick-and-hold, stack,
// and the helpers they share with the Modular Goal Fetch Arm's experts (sim/task/fetch_experts).
// They read only what an environment observes (ArmObservation) and produce the env's 4-D
// actions. Each is a small state machine driven by a = clip((target − grip) / action_scale_m),
// which under the mocap weld closes about 60 % of the remaining distance per env step. Call Act
// once per env step until done().
#pragma once

#include "sim/arm/arm_state.h"
#include "sim/arm/fetch_arm_config.h"

namespace im3hrl::sim::tools {

// The finger action (a[3]) that opens or closes the gripper.
inline constexpr double kOpen = 1.0;
inline constexpr double kClose = -1.0;

// The env action that moves the grip toward `target`: a = clip(gain · (target − grip) /
// action_scale_m, −1, 1) per axis, with `fingers` as a[3] (docs/physics.md).
arm::Action Toward(const arm::Vec3d& grip, const arm::Vec3d& target, double fingers,
                   double action_scale_m, double gain = 1.0);
double Distance(const arm::Vec3d& a, const arm::Vec3d& b);
double DistanceXY(const arm::Vec3d& a, const arm::Vec3d& b);  // in the horizontal plane

class ScriptedController {
 public:
  virtual ~ScriptedController() = default;
  virtual arm::Action Act(const arm::ArmObservation& obs) = 0;
  virtual bool done() const = 0;

 protected:
  // The arm's action scale and cube size: the controllers' targets are in metres.
  explicit ScriptedController(const arm::FetchArmConfig& arm)
      : action_scale_m_(arm.action_scale_m), cube_size_m_(arm.cube_size_m()) {}
  arm::Action Toward(const arm::Vec3d& grip, const arm::Vec3d& target, double fingers) const {
    return tools::Toward(grip, target, fingers, action_scale_m_);
  }
  double action_scale_m() const { return action_scale_m_; }
  double cube_size_m() const { return cube_size_m_; }

 private:
  double action_scale_m_;
  double cube_size_m_;
};

// Pushes cube `cube` along the table to `goal_m` (x, y; z ignored) with the closed fingers
// riding on the table behind it, in up to 3 straight segments along the cube's faces.
class PushController : public ScriptedController {
 public:
  enum class Phase { kAbove, kDescend, kPush, kRetreat, kDone };
  PushController(const arm::FetchArmConfig& arm, int cube, const arm::Vec3d& goal_m,
                 int max_push_steps = 120);
  arm::Action Act(const arm::ArmObservation& obs) override;
  bool done() const override { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }

 private:
  int cube_;
  arm::Vec3d goal_m_;
  int max_push_steps_;
  Phase phase_ = Phase::kAbove;
  int steps_in_phase_ = 0;
  static constexpr int kMaxSegments = 3;
  arm::Vec3d retreat_m_{};
  double ux_ = 0, uy_ = 0;  // push direction of the current segment
  int segments_ = 0;
};

// Grasps cube `cube` from above, lifts it until its centre is at `hold_z_m`, and holds it
// there for `hold_steps` env steps.
class PickAndHoldController : public ScriptedController {
 public:
  enum class Phase { kAbove, kDescend, kClose, kLift, kHold, kDone };
  PickAndHoldController(const arm::FetchArmConfig& arm, int cube, double hold_z_m,
                        int hold_steps = 50);
  arm::Action Act(const arm::ArmObservation& obs) override;
  bool done() const override { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }

 private:
  int cube_;
  double hold_z_m_;
  int hold_steps_;
  Phase phase_ = Phase::kAbove;
  int steps_in_phase_ = 0;
  arm::Vec3d hold_grip_m_{};
};

// Picks cube `top` and releases it centred on cube `bottom`, retreats 10 cm up, then keeps
// still for `observe_steps` env steps (a = 0) so the stack can be checked.
class StackController : public ScriptedController {
 public:
  enum class Phase {
    kAbove,
    kDescend,
    kClose,
    kLift,
    kCarry,
    kLower,
    kRelease,
    kRetreat,
    kObserve,
    kDone
  };
  StackController(const arm::FetchArmConfig& arm, int top, int bottom, int observe_steps = 50);
  arm::Action Act(const arm::ArmObservation& obs) override;
  bool done() const override { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }

 private:
  int top_, bottom_;
  int observe_steps_;
  Phase phase_ = Phase::kAbove;
  int steps_in_phase_ = 0;
  arm::Vec3d retreat_m_{};
};

}  // namespace im3hrl::sim::tools
