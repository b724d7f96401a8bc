// sim/arm/internal/weld_controller.h — internal: the robot's accelerations as MuJoCo 2.2.2's Euler
// step computes them, with its soft mocap weld (docs/physics.md). Every physics step:
//   f    = τ_applied − (c + g)                    (net generalized force, RobotDynamics)
//   M_a  = M + diag(armature)                     (armature is a diagonal term, not an inertia)
//   F    = (A + R)⁻¹ (a_ref − a0),  A = J M_a⁻¹ Jᵀ,  a0 = J M_a⁻¹ f_model
//   udot = (M_a + h·diag(damping))⁻¹ (f + Jᵀ F)   (joint damping integrated implicitly)
// with a_ref = −B·v − K·imp·r, R = (1 − imp)/imp · invweight0 and imp from the norm of the
// 6-row residual (MuJoCo's getposdim for a weld). Rows 0..2: gripper_link origin position;
// rows 3..5: vector part of the orientation-error quaternion, Jacobian halved (MuJoCo's weld).
// Two MuJoCo 2.2.2 details matter and are reproduced: the constraint acceleration is J·udot
// (no J̇u term), and mj_diagApprox gives all 6 weld rows the body's *translational*
// invweight0 (its weld-row counter is reset on every row), which makes the orientation hold
// about 16× stiffer than the rotational invweight would; without it the gripper tilts by
// up to 20° near the reach limit where MuJoCo's stays within a few degrees.
// The weld is blind to contact and joint stops: f_model = f − excluded (pitfall 9).
#pragma once

#include <array>

#include "Simbody.h"
#include "sim/arm/fetch_arm_config.h"
#include "sim/arm/internal/fetch_model.h"
#include "sim/arm/internal/robot_dynamics.h"

namespace im3hrl::sim::arm::internal {

struct WeldTarget {
  SimTK::Vec3 position_m{0};      // of the gripper_link origin
  SimTK::Quaternion orientation;  // of the gripper_link frame
};

class WeldController {
 public:
  // Computes invweight0 as MuJoCo does at qpos0: the mean translational diagonal of
  // J M_a⁻¹ Jᵀ at gripper_link's centre of mass, with MuJoCo's finger armature (100) in M_a;
  // `reference` (arm at q = 0) realized to Position.
  WeldController(const FetchModel& model, const WeldConfig& config, double physics_step_s,
                 const SimTK::State& reference);

  // State realized to Velocity. `applied_tau`: every generalized force on the robot dofs
  // (joint forces, contact); `excluded_tau`: the part the weld must not see (contact, stops,
  // finger coupling). Writes the robot's udot[0..8].
  void Solve(const SimTK::State& state, const JointFrames& frames, const WeldTarget& target,
             const double* applied_tau, const double* excluded_tau, double* udot) const;

  double invweight() const { return invweight_; }

 private:
  double Impedance(double violation) const;
  // Weld-row Jacobian (translation of `point` on the gripper body, then half-angle rows).
  void Jacobian(const SimTK::State& state, const JointFrames& frames, const SimTK::Vec3& point,
                double (&jac)[6][kRobotBodies]) const;

  const FetchModel& model_;
  RobotDynamics dynamics_;
  WeldConfig config_;
  double step_s_;
  double stiffness_ = 0;  // K = 1/(dmax² tc² ζ²), multiplied by imp
  double damping_ = 0;    // B = 2/(dmax tc)
  double invweight_ = 0;
  std::array<double, kRobotBodies> armature_{};
  std::array<double, kRobotBodies> joint_damping_{};  // integrated implicitly
};

}  // namespace im3hrl::sim::arm::internal
