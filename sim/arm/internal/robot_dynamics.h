// sim/arm/internal/robot_dynamics.h — internal: rigid-body dynamics of the robot's 9 dofs (7 arm
// pins, 2 finger sliders) on top of Simbody's kinematics: the mass matrix by the composite-rigid-
// body algorithm and the bias forces c(q, u) + g(q) by recursive Newton–Euler, both in
// spatial vectors about the Ground origin, from the body poses Simbody realized.
// Why not Simbody's own forward dynamics: MuJoCo's armature is a diagonal term of M that no
// rigid body can carry, and realize(Acceleration) heap-allocates two temporaries per call
// (SimbodyMatterSubsystemRep::calcTreeForwardDynamicsOperator). Both results are checked
// against Simbody's M and forward dynamics in tests/sim/robot_dynamics_test.cc.
#pragma once

#include <array>

#include "Simbody.h"
#include "sim/arm/internal/fetch_model.h"

namespace im3hrl::sim::arm::internal {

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

class RobotDynamics {
 public:
  explicit RobotDynamics(const FetchModel& model) : model_(model) {}

  // M at the state's configuration (realized to Position).
  void MassMatrix(const SimTK::State& state, double (&m)[kRobotBodies][kRobotBodies]) const;
  // M and the bias b = c(q, u) + g(q), the generalized force that holds udot = 0 against
  // gravity and velocity terms (state realized to Position; u read from the state).
  void MassAndBias(const SimTK::State& state, const JointFrames& frames,
                   double (&m)[kRobotBodies][kRobotBodies], double (&bias)[kRobotBodies]) const;

 private:
  const FetchModel& model_;
};

}  // namespace im3hrl::sim::arm::internal
