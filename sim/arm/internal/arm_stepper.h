// sim/arm/internal/arm_stepper.h — internal: one fixed physics step of the scene, semi-explicit
// Euler. Order: realize(Velocity) (Simbody kinematics); joint forces (damping, springs, penalty
// stops, finger servos and their coupling) and contact forces; the WeldController gives the
// robot's udot (MuJoCo's armature, weld and implicit damping over our CRBA/RNEA dynamics);
// each cube's udot is Newton–Euler for a uniform cube (isotropic inertia: no gyroscopic
// term); then u += h·udot, q += h·N(q)·u (Simbody's N), cube quaternions renormalised,
// t += h. Contact friction anchors advance exactly once per step (docs/physics.md,
// Simbody pitfalls). Nothing here allocates once constructed.
#pragma once

#include <array>
#include <vector>

#include "Simbody.h"
#include "sim/arm/internal/contact_state.h"
#include "sim/arm/internal/fetch_model.h"
#include "sim/arm/internal/robot_dynamics.h"
#include "sim/arm/internal/scene_contacts.h"
#include "sim/arm/internal/weld_controller.h"

namespace im3hrl::sim::arm::internal {

struct StepInputs {
  WeldTarget target;
  std::array<double, 2> finger_command_m{};  // right, left servo set-points
};

class ArmStepper {
 public:
  ArmStepper(FetchModel& model, const WeldController& weld, SceneContacts& contacts);

  void PhysicsStep(SimTK::State& state, const StepInputs& inputs,
                   std::vector<ContactPairState>& contacts);

 private:
  void JointForces(const SimTK::State& state, const StepInputs& inputs);

  FetchModel& model_;
  const WeldController& weld_;
  SceneContacts& contacts_;
  double step_s_;
  double cube_mass_kg_, cube_inertia_kgm2_;
  JointFrames frames_;
  std::array<double, kRobotBodies> applied_tau_{};   // all generalized forces on the robot
  std::array<double, kRobotBodies> excluded_tau_{};  // the part the weld must not see
  SimTK::Vector udot_, u_next_, qdot_;               // scratch, sized once
};

}  // namespace im3hrl::sim::arm::internal
