// Our robot dynamics (composite-rigid-body M, Newton–Euler bias) against Simbody's own, and
// the weld's invweight0 against MuJoCo's. The stepper integrates the robot with these, so
// they must equal what Simbody computes for the same rigid bodies.
#include "sim/arm/internal/robot_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/arm/internal/weld_controller.h"

namespace im3hrl::sim::arm::internal {
namespace {

struct Fixture {
  FetchArmConfig config;
  FetchModel model{config};
  SimTK::State state = model.default_state();

  // A configuration and velocity far from the setup pose, fingers apart.
  Fixture() {
    for (int i = 0; i < kRobotBodies; ++i) {
      state.updQ()[i] = i < kArmJoints ? 0.7 * std::sin(1.3 * i + 0.2) : 0.01 + 0.01 * i;
      state.updU()[i] = 1.5 * std::cos(0.9 * i + 0.5);
    }
    model.system().realize(state, SimTK::Stage::Position);
  }
};

TEST(RobotDynamicsTest, MassMatrixEqualsSimbodys) {
  Fixture f;
  RobotDynamics dynamics(f.model);
  double ours[kRobotBodies][kRobotBodies];
  dynamics.MassMatrix(f.state, ours);
  SimTK::Matrix simbody;
  f.model.matter().calcM(f.state, simbody);
  for (int i = 0; i < kRobotBodies; ++i) {
    for (int j = 0; j < kRobotBodies; ++j) {
      EXPECT_NEAR(ours[i][j], simbody(i, j), 1e-12 * (1 + std::abs(simbody(i, j))))
          << "M(" << i << ", " << j << ")";
    }
  }
}

TEST(RobotDynamicsTest, BiasForcesMatchSimbodysForwardDynamics) {
  // Simbody with gravity only (the injected-force buffers are zero): M·udot = −(c + g).
  Fixture f;
  f.model.body_forces().setToZero();
  f.model.mobility_forces().setToZero();
  f.model.system().realize(f.state, SimTK::Stage::Acceleration);
  RobotDynamics dynamics(f.model);
  JointFrames frames;
  ComputeJointFrames(f.model, f.state, frames);
  double m[kRobotBodies][kRobotBodies], bias[kRobotBodies];
  dynamics.MassAndBias(f.state, frames, m, bias);
  const SimTK::Vector& udot = f.state.getUDot();
  for (int i = 0; i < kRobotBodies; ++i) {
    double mu = 0;
    for (int j = 0; j < kRobotBodies; ++j) mu += m[i][j] * udot[j];
    EXPECT_NEAR(mu, -bias[i], 1e-9 * (1 + std::abs(bias[i]))) << "dof " << i;
  }
}

TEST(RobotDynamicsTest, GeneralizedForceOfABodyForceMatchesSimbodys) {
  // A spatial force on the right finger: J_bodyᵀ F from AddGeneralizedForce vs Simbody.
  Fixture f;
  JointFrames frames;
  ComputeJointFrames(f.model, f.state, frames);
  const SimTK::Vec3 torque(0.3, -0.2, 0.5), force(2.0, -1.0, 4.0);
  double ours[kRobotBodies] = {};
  const SimTK::Vec3 origin = f.model.robot_body(kRightFinger).getBodyOriginLocation(f.state);
  AddGeneralizedForce(frames, kRightFinger, origin, torque, force, ours);
  SimTK::Vector_<SimTK::SpatialVec> body_forces(f.model.matter().getNumBodies());
  body_forces.setToZero();
  body_forces[f.model.robot_index(kRightFinger)] = SimTK::SpatialVec(torque, force);
  SimTK::Vector simbody;
  f.model.matter().multiplyBySystemJacobianTranspose(f.state, body_forces, simbody);
  for (int i = 0; i < kRobotBodies; ++i) EXPECT_NEAR(ours[i], simbody[i], 1e-12) << "dof " << i;
}

TEST(WeldControllerTest, InvweightIsCloseToMuJoCos) {
  // MuJoCo 2.2.2 body_invweight0 of gripper_link in the PnP model: 0.045879 (translation,
  // fetch_mujoco_bench --info). Ours lacks the base, torso and head dofs MuJoCo keeps.
  Fixture f;
  SimTK::State reference = f.model.default_state();
  f.model.system().realize(reference, SimTK::Stage::Position);
  WeldController weld(f.model, f.config.weld, f.config.physics_step_s, reference);
  EXPECT_NEAR(weld.invweight(), 0.045879, 0.1 * 0.045879);
}

}  // namespace
}  // namespace im3hrl::sim::arm::internal
