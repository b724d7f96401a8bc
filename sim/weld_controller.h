// sim/weld_controller.h — internal: the robot's accelerations as MuJoCo computes them, with
// its soft mocap weld (fetch-model.md §1.4, §2.8).
// Simbody's forward dynamics gives udot_sb = M⁻¹ f for the rigid links (f: every applied force
// minus gravity and velocity terms). Our own composite-rigid-body M recovers f = M·udot_sb;
// then, every physics step and exactly as MuJoCo 2.2.2's Euler integrator does:
//   M_a = M + diag(armature)                  (armature is a diagonal term, not an inertia)
//   F   = (A + R)⁻¹ (a_ref − a0),  A = J M_a⁻¹ Jᵀ,  a0 = J M_a⁻¹ f_model
//   udot = (M_a + h·diag(damping))⁻¹ (f + Jᵀ F)  (joint damping integrated implicitly)
// with a_ref = −B·v − K·imp·r, R = (1 − imp)/imp · invweight0 and imp from the norm of the
// 6-row residual (MuJoCo's getposdim for a weld). Rows 0..2: gripper_link origin position;
// rows 3..5: vector part of the orientation-error quaternion, Jacobian halved (MuJoCo's weld).
// Two MuJoCo 2.2.2 details matter and are reproduced: the constraint acceleration is J·udot
// (no J̇u term), and mj_diagApprox gives all 6 weld rows the body's *translational*
// invweight0 (its weld-row counter is reset on every row), which makes the orientation hold
// about 16× stiffer than the rotational invweight would; without it the gripper tilts by
// up to 20° near the reach limit where MuJoCo's stays within a few degrees.
// The weld is blind to contact and joint stops: f_model = f − excluded (pitfall 9).
// Nothing here calls a Simbody operator (calcM, multiplyByMInv, ...): they allocate.
#pragma once

#include <array>

#include "Simbody.h"
#include "sim/fetch_arm_config.h"
#include "sim/fetch_model.h"

namespace im3hrl::sim {

// Joint axes and origins of the 9 robot dofs in Ground at one configuration.
struct JointFrames {
  std::array<SimTK::Vec3, kRobotBodies> axis;
  std::array<SimTK::Vec3, kRobotBodies> origin;
};

void ComputeJointFrames(const FetchModel& model, const SimTK::State& state, JointFrames& out);

// Adds the generalized forces of a spatial force on robot body `body` (torque about the body
// origin, force; both in Ground) to tau[0..8]: tau += J_bodyᵀ · (torque, force).
void AddGeneralizedForce(const JointFrames& frames, int body, const SimTK::Vec3& body_origin,
                         const SimTK::Vec3& torque, const SimTK::Vec3& force, double* tau);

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

  // State realized to Acceleration with every force but the weld; `udot` holds Simbody's
  // udot on entry. Rewrites udot[0..8] (the robot) as described above; cube entries stay.
  void Solve(const SimTK::State& state, const WeldTarget& target, const double* excluded_tau,
             double* udot);

  // The rigid-body 9×9 mass matrix (no armature) at `state` (realized to Position).
  void MassMatrix(const SimTK::State& state, double (&m)[kRobotBodies][kRobotBodies]) const;
  double invweight() const { return invweight_; }

 private:
  double Impedance(double violation) const;
  // Weld-row Jacobian (translation of `point` on the gripper body, then half-angle rows).
  void Jacobian(const SimTK::State& state, const JointFrames& frames, const SimTK::Vec3& point,
                double (&jac)[6][kRobotBodies]) const;

  const FetchModel& model_;
  WeldConfig config_;
  double step_s_;
  double stiffness_ = 0;  // K = 1/(dmax² tc² ζ²), multiplied by imp
  double damping_ = 0;    // B = 2/(dmax tc)
  double invweight_ = 0;
  std::array<double, kRobotBodies> armature_{};
  std::array<double, kRobotBodies> joint_damping_{};  // integrated implicitly
  JointFrames frames_;                                // scratch
};

}  // namespace im3hrl::sim
