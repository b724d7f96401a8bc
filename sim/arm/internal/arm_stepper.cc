#include "sim/arm/internal/arm_stepper.h"

#include <algorithm>
#include <cmath>

namespace im3hrl::sim::arm::internal {
namespace {

constexpr double kCubeJointDamping = 0.01;  // MuJoCo: free joint damping="0.01"
constexpr double kGravity_mps2 = 9.81;

// A one-sided penalty stop: pushes back beyond [lower, upper], never pulls.
double StopForce(double q, double u, double lower, double upper, double k, double c) {
  if (q < lower) return std::max(0.0, k * (lower - q) - c * u);
  if (q > upper) return std::min(0.0, -k * (q - upper) - c * u);
  return 0;
}

}  // namespace

ArmStepper::ArmStepper(FetchModel& model, const WeldController& weld, SceneContacts& contacts)
    : model_(model),
      weld_(weld),
      contacts_(contacts),
      step_s_(model.config().physics_step_s),
      cube_mass_kg_(model.config().cube_mass_kg),
      cube_inertia_kgm2_(model.config().cube_mass_kg * 4 * model.config().cube_half_size_m *
                         model.config().cube_half_size_m / 6),
      udot_(model.nu()),
      u_next_(model.nu()),
      qdot_(model.nq()) {}

void ArmStepper::JointForces(const SimTK::State& state, const StepInputs& inputs) {
  const FetchArmConfig& config = model_.config();
  const double* q = &state.getQ()[0];
  const double* u = &state.getU()[0];
  double* tau = &model_.mobility_forces()[0];

  // Arm: damping (the WeldController integrates it implicitly), the forearm spring, and
  // penalty stops kept out of the weld's model: with them in a0 the weld cancels them and
  // the arm contorts (docs/physics.md).
  for (int j = 0; j < kArmJoints; ++j) {
    const ArmJointSpec& spec = ArmJoints()[j];
    tau[j] = -spec.damping_nms * u[j] - spec.stiffness_nm * q[j];
    if (spec.limited) {
      const double stop = StopForce(q[j], u[j], spec.lower_rad, spec.upper_rad,
                                    config.joint_limit_stiffness_nm_per_rad,
                                    config.joint_limit_damping_nms_per_rad);
      tau[j] += stop;
      excluded_tau_[j] += stop;
    }
  }

  // Fingers: position servos (in the weld's model, as MuJoCo's actuators are), stops and the
  // soft mimic coupling (outside it).
  const FingerConfig& fc = config.fingers;
  const double coupling = -fc.mimic_stiffness_n_per_m * (q[kRightFinger] - q[kLeftFinger]) -
                          fc.mimic_damping_ns_per_m * (u[kRightFinger] - u[kLeftFinger]);
  for (int f : {kRightFinger, kLeftFinger}) {
    const double servo =
        fc.servo_stiffness_n_per_m * (inputs.finger_command_m[f - kRightFinger] - q[f]) -
        fc.servo_damping_ns_per_m * u[f];
    const double stop = StopForce(q[f], u[f], 0, FetchModel::kFingerMax_m,
                                  fc.limit_stiffness_n_per_m, fc.limit_damping_ns_per_m);
    const double mimic = f == kRightFinger ? coupling : -coupling;
    tau[f] = servo + stop + mimic;
    excluded_tau_[f] += stop + mimic;
  }

  for (int c = 0; c < model_.num_cubes(); ++c) {
    for (int k = 0; k < 6; ++k) {
      const int i = model_.cube_u(c) + k;
      tau[i] = -kCubeJointDamping * u[i];
    }
  }
}

void ArmStepper::PhysicsStep(SimTK::State& state, const StepInputs& inputs,
                             std::vector<ContactPairState>& contacts) {
  model_.system().realize(state, SimTK::Stage::Velocity);
  ComputeJointFrames(model_, state, frames_);

  excluded_tau_.fill(0);
  model_.body_forces().setToZero();
  JointForces(state, inputs);
  std::array<double, kRobotBodies> contact_tau{};
  contacts_.Apply(state, frames_, contacts, model_.body_forces(), contact_tau.data());
  const double* joint_tau = &model_.mobility_forces()[0];
  for (int i = 0; i < kRobotBodies; ++i) {
    applied_tau_[i] = joint_tau[i] + contact_tau[i];
    excluded_tau_[i] += contact_tau[i];
  }

  const int nu = model_.nu();
  const int nq = model_.nq();
  double* udot = &udot_[0];
  weld_.Solve(state, frames_, inputs.target, applied_tau_.data(), excluded_tau_.data(), udot);
  // Cubes: u = (ω, v) in Ground; the body force is (torque about the centre, force).
  for (int c = 0; c < model_.num_cubes(); ++c) {
    const SimTK::SpatialVec& f = model_.body_forces()[model_.cube_index(c)];
    const int iu = model_.cube_u(c);
    for (int k = 0; k < 3; ++k) {
      udot[iu + k] = (f[0][k] + joint_tau[iu + k]) / cube_inertia_kgm2_;
      udot[iu + 3 + k] = (f[1][k] + joint_tau[iu + 3 + k]) / cube_mass_kg_;
    }
    udot[iu + 5] -= kGravity_mps2;
  }

  // Semi-explicit Euler: new velocities first, then positions from them.
  const double h = step_s_;
  const double* u = &state.getU()[0];
  double* u_next = &u_next_[0];
  for (int i = 0; i < nu; ++i) u_next[i] = u[i] + h * udot[i];
  model_.matter().multiplyByN(state, false, u_next_, qdot_);
  std::copy(u_next, u_next + nu, &state.updU()[0]);
  double* q = &state.updQ()[0];
  const double* qdot = &qdot_[0];
  for (int i = 0; i < nq; ++i) q[i] += h * qdot[i];
  for (int c = 0; c < model_.num_cubes(); ++c) {
    double* quat = q + model_.cube_q(c);
    const double n =
        std::sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3]);
    for (int k = 0; k < 4; ++k) quat[k] /= n;
  }
  state.setTime(state.getTime() + h);
}

}  // namespace im3hrl::sim::arm::internal
