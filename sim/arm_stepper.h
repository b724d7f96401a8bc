// sim/arm_stepper.h — internal: one fixed physics step of the scene, semi-explicit Euler.
// Order: realize(Velocity); joint forces (damping, springs, penalty stops, finger servos and
// their coupling) and contact forces into the injected-force buffers; realize(Acceleration)
// gives Simbody's rigid-body udot; the WeldController turns the robot's part into MuJoCo's
// (armature, weld, implicit damping); then u += h·udot, q += h·N(q)·u,
// cube quaternions renormalised, t += h. The loop realizes Dynamics exactly once per step,
// which the stateful friction anchors rely on (fetch-model.md §2.8 pitfall 7). Nothing here
// allocates once constructed.
#pragma once

#include <array>
#include <vector>

#include "Simbody.h"
#include "sim/contact_state.h"
#include "sim/fetch_model.h"
#include "sim/scene_contacts.h"
#include "sim/weld_controller.h"

namespace im3hrl::sim {

struct StepInputs {
  WeldTarget target;
  std::array<double, 2> finger_command_m{};  // right, left servo set-points
};

class ArmStepper {
 public:
  ArmStepper(FetchModel& model, WeldController& weld, SceneContacts& contacts);

  void PhysicsStep(SimTK::State& state, const StepInputs& inputs,
                   std::vector<ContactPairState>& contacts);

 private:
  void JointForces(const SimTK::State& state, const StepInputs& inputs);

  FetchModel& model_;
  WeldController& weld_;
  SceneContacts& contacts_;
  double step_s_;
  std::array<double, kRobotBodies> excluded_tau_{};  // forces the weld must not see
  SimTK::Vector udot_, u_next_, qdot_;               // scratch, sized once
};

}  // namespace im3hrl::sim
