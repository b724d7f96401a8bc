#include "sim/arm/internal/weld_controller.h"

#include <algorithm>
#include <cmath>

#include "sim/arm/internal/small_linalg.h"

namespace im3hrl::sim::arm::internal {
namespace {

using SimTK::Vec3;

constexpr int kN = kRobotBodies;

}  // namespace

WeldController::WeldController(const FetchModel& model, const WeldConfig& config,
                               double physics_step_s, const SimTK::State& reference)
    : model_(model), dynamics_(model), config_(config), step_s_(physics_step_s) {
  // MuJoCo never lets the time constant drop below two physics steps.
  const double tc = std::max(config_.time_constant_s, 2 * physics_step_s);
  const double dmax = config_.impedance_max;
  stiffness_ = 1.0 / (dmax * dmax * tc * tc * config_.damping_ratio * config_.damping_ratio);
  damping_ = 2.0 / (dmax * tc);
  for (int j = 0; j < kArmJoints; ++j) {
    armature_[j] = ArmJoints()[j].armature_kgm2;
    joint_damping_[j] = ArmJoints()[j].damping_nms;
  }

  // body_invweight0 of gripper_link (engine_setconst.c): J at its centre of mass. MuJoCo's
  // fingers carry armature 100, which locks them to the gripper in this average.
  constexpr double kMuJoCoFingerArmature = 100;
  double m[kN][kN];
  dynamics_.MassMatrix(reference, m);
  for (int i = 0; i < kN; ++i) m[i][i] += i < kArmJoints ? armature_[i] : kMuJoCoFingerArmature;
  Cholesky(m);
  JointFrames frames;
  ComputeJointFrames(model_, reference, frames);
  double jac[6][kN];
  Jacobian(reference, frames, FetchModel::GripperLinkCom(), jac);
  double diag[3];
  for (int r = 0; r < 3; ++r) {
    double col[kN];
    for (int i = 0; i < kN; ++i) col[i] = jac[r][i];
    CholeskySolve(m, col);
    diag[r] = 0;
    for (int i = 0; i < kN; ++i) diag[r] += jac[r][i] * col[i];
  }
  invweight_ = (diag[0] + diag[1] + diag[2]) / 3;
}

double WeldController::Impedance(double violation) const {
  const double d0 = config_.impedance_min;
  const double d1 = config_.impedance_max;
  const double x = violation / config_.impedance_width_m;
  if (x >= 1) return d1;
  const double p = config_.impedance_power;
  const double mid = config_.impedance_midpoint;
  double y;
  if (p == 1) {
    y = x;
  } else if (x <= mid) {
    y = std::pow(x, p) / std::pow(mid, p - 1);
  } else {
    y = 1 - std::pow(1 - x, p) / std::pow(1 - mid, p - 1);
  }
  return d0 + y * (d1 - d0);
}

void WeldController::Jacobian(const SimTK::State& state, const JointFrames& frames,
                              const Vec3& point, double (&jac)[6][kN]) const {
  const Vec3 p = model_.robot_body(kGripperBody).getBodyTransform(state) * point;
  for (int r = 0; r < 6; ++r) {
    for (int j = kArmJoints; j < kN; ++j) jac[r][j] = 0;  // fingers do not move the gripper
  }
  for (int j = 0; j < kArmJoints; ++j) {
    const Vec3 lin = frames.axis[j] % (p - frames.origin[j]);
    for (int k = 0; k < 3; ++k) {
      jac[k][j] = lin[k];
      jac[3 + k][j] = 0.5 * frames.axis[j][k];
    }
  }
}

void WeldController::Solve(const SimTK::State& state, const JointFrames& frames,
                           const WeldTarget& target, const double* applied_tau,
                           const double* excluded_tau, double* udot) const {
  // f = τ_applied − (c + g): the net generalized force.
  double m[kN][kN];
  double bias[kN];
  dynamics_.MassAndBias(state, frames, m, bias);
  double f[kN];
  for (int i = 0; i < kN; ++i) f[i] = applied_tau[i] - bias[i];

  // Gripper frame kinematics.
  double jac[6][kN];
  Jacobian(state, frames, FetchModel::GripperOffset(), jac);
  const SimTK::MobilizedBody& gripper = model_.robot_body(kGripperBody);
  const SimTK::Transform& x = gripper.getBodyTransform(state);
  const SimTK::SpatialVec& vel = gripper.getBodyVelocity(state);
  const Vec3 offset = x.R() * FetchModel::GripperOffset();
  const Vec3& w = vel[0];
  const Vec3 p = x.p() + offset;
  const Vec3 v = vel[1] + w % offset;

  // M_a = M + armature = L Lᵀ; with Y = L⁻¹ Jᵀ, A = J M_a⁻¹ Jᵀ = Yᵀ Y and
  // a0 = J M_a⁻¹ f_model = Yᵀ (L⁻¹ f_model): forward substitutions only.
  double ma[kN][kN];
  std::copy(&m[0][0], &m[0][0] + kN * kN, &ma[0][0]);
  for (int i = 0; i < kN; ++i) ma[i][i] += armature_[i];
  Cholesky(ma);
  double y[6][kN];
  for (int r = 0; r < 6; ++r) {
    for (int i = 0; i < kN; ++i) y[r][i] = jac[r][i];
    ForwardSubstitute(ma, y[r]);
  }
  double z[kN];
  for (int i = 0; i < kN; ++i) z[i] = f[i] - excluded_tau[i];
  ForwardSubstitute(ma, z);

  // Orientation error q_gripper ⊗ q_target⁻¹, shortest way round.
  const SimTK::Quaternion qg = x.R().convertRotationToQuaternion();
  const SimTK::Quaternion& qt = target.orientation;
  double e[4] = {qg[0] * qt[0] + qg[1] * qt[1] + qg[2] * qt[2] + qg[3] * qt[3],
                 -qg[0] * qt[1] + qg[1] * qt[0] - qg[2] * qt[3] + qg[3] * qt[2],
                 -qg[0] * qt[2] + qg[1] * qt[3] + qg[2] * qt[0] - qg[3] * qt[1],
                 -qg[0] * qt[3] - qg[1] * qt[2] + qg[2] * qt[1] + qg[3] * qt[0]};
  if (e[0] < 0) {
    for (double& c : e) c = -c;
  }
  double r[6], vc[6];
  double violation_sq = 0;
  for (int k = 0; k < 3; ++k) {
    r[k] = p[k] - target.position_m[k];
    r[3 + k] = e[1 + k];
    vc[k] = v[k];
    vc[3 + k] = 0.5 * w[k];
  }
  for (double ri : r) violation_sq += ri * ri;
  const double imp = Impedance(std::sqrt(violation_sq));
  const double compliance = (1 - imp) / imp;

  // (A + R) F = a_ref − a0.
  double lhs[6][6], rhs[6];
  for (int i = 0; i < 6; ++i) {
    double a0 = 0;
    for (int k = 0; k < kN; ++k) a0 += y[i][k] * z[k];
    rhs[i] = -damping_ * vc[i] - stiffness_ * imp * r[i] - a0;
    for (int j = 0; j <= i; ++j) {
      double s = 0;
      for (int k = 0; k < kN; ++k) s += y[i][k] * y[j][k];
      lhs[i][j] = lhs[j][i] = s;
    }
    lhs[i][i] += compliance * invweight_;
  }
  Cholesky(lhs);
  CholeskySolve(lhs, rhs);

  // udot = (M_a + h·D)⁻¹ (f + Jᵀ F): MuJoCo's Euler with implicit joint damping.
  double g[kN];
  for (int k = 0; k < kN; ++k) {
    double s = f[k];
    for (int i = 0; i < 6; ++i) s += jac[i][k] * rhs[i];
    g[k] = s;
  }
  double mi[kN][kN];
  std::copy(&m[0][0], &m[0][0] + kN * kN, &mi[0][0]);
  for (int i = 0; i < kN; ++i) mi[i][i] += armature_[i] + step_s_ * joint_damping_[i];
  Cholesky(mi);
  CholeskySolve(mi, g);
  for (int i = 0; i < kN; ++i) udot[i] = g[i];
}

}  // namespace im3hrl::sim::arm::internal
