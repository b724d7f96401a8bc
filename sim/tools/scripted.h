// sim/tools/scripted.h — scripted controllers for the Fetch arm: push, pick-and-hold, stack.
// They read only what an environment observes (ArmObservation) and produce the env's 4-D
// actions, so experts for the Modular Goal Fetch Arm can reuse them. Each is a small state
// machine driven by a = clip((target − grip) / 0.05), which under the mocap weld closes about
// 60 % of the remaining distance per env step. Call Act once per env step until done().
#pragma once

#include "sim/arm/arm_state.h"

namespace im3hrl::sim::tools {

class ScriptedController {
 public:
  virtual ~ScriptedController() = default;
  virtual arm::Action Act(const arm::ArmObservation& obs) = 0;
  virtual bool done() const = 0;
};

// Pushes cube `cube` along the table to `goal_m` (x, y; z ignored) with the closed fingers
// riding on the table behind it, in up to 3 straight segments along the cube's faces.
class PushController : public ScriptedController {
 public:
  enum class Phase { kAbove, kDescend, kPush, kRetreat, kDone };
  PushController(int cube, const arm::Vec3d& goal_m, int max_push_steps = 120);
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
  PickAndHoldController(int cube, double hold_z_m, int hold_steps = 50);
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
  StackController(int top, int bottom, double cube_size_m = 0.05, int observe_steps = 50);
  arm::Action Act(const arm::ArmObservation& obs) override;
  bool done() const override { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }

 private:
  int top_, bottom_;
  double cube_size_m_;
  int observe_steps_;
  Phase phase_ = Phase::kAbove;
  int steps_in_phase_ = 0;
  arm::Vec3d retreat_m_{};
};

}  // namespace im3hrl::sim::tools
