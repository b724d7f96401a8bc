#include "sim/weld_controller.h"

#include <algorithm>
#include <cmath>

#include "engine/check.h"

namespace im3hrl::sim {
namespace {

using SimTK::Mat33;
using SimTK::Vec3;

constexpr int kN = kRobotBodies;

// Spatial inertia about the Ground origin, for spatial velocities (ω, v of the origin):
// [[I_c − m [c]×², m [c]×], [−m [c]×, m 1]]. Stored as its two distinct blocks and the mass.
struct SpatialInertia {
  Mat33 rotational{0};
  Mat33 coupling{0};  // m [c]×
  double mass = 0;

  void Add(const SpatialInertia& o) {
    rotational += o.rotational;
    coupling += o.coupling;
    mass += o.mass;
  }
  // Momentum (angular about the origin, linear) of the spatial velocity (w, v).
  void Apply(const Vec3& w, const Vec3& v, Vec3& angular, Vec3& linear) const {
    angular = rotational * w + coupling * v;
    linear = mass * v - coupling * w;
  }
};

Mat33 Cross(const Vec3& c) { return Mat33(0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0); }

// In-place Cholesky of a symmetric positive definite n×n matrix (lower triangle).
template <int n>
void Cholesky(double (&m)[n][n]) {
  for (int j = 0; j < n; ++j) {
    double d = m[j][j];
    for (int k = 0; k < j; ++k) d -= m[j][k] * m[j][k];
    IM3HRL_DEMAND(d > 0, "matrix not positive definite at row " << j << " (" << d << ")");
    m[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double s = m[i][j];
      for (int k = 0; k < j; ++k) s -= m[i][k] * m[j][k];
      m[i][j] = s / m[j][j];
    }
  }
}

template <int n>
void CholeskySolve(const double (&l)[n][n], double (&x)[n]) {
  for (int i = 0; i < n; ++i) {
    double s = x[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * x[k];
    x[i] = s / l[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * x[k];
    x[i] = s / l[i][i];
  }
}

}  // namespace

void ComputeJointFrames(const FetchModel& model, const SimTK::State& state, JointFrames& out) {
  for (int b = 0; b < kN; ++b) {
    const SimTK::Transform& x = model.robot_body(b).getBodyTransform(state);
    out.axis[b] = x.R() * model.joint_axis(b);
    out.origin[b] = x.p();
  }
}

void AddGeneralizedForce(const JointFrames& frames, int body, const Vec3& body_origin,
                         const Vec3& torque, const Vec3& force, double* tau) {
  // Every robot body hangs below all 7 arm joints; a finger adds its own slider.
  for (int j = 0; j < kArmJoints; ++j) {
    const Vec3 moment = torque + (body_origin - frames.origin[j]) % force;
    tau[j] += SimTK::dot(frames.axis[j], moment);
  }
  if (body == kRightFinger || body == kLeftFinger) {
    tau[body] += SimTK::dot(frames.axis[body], force);
  }
}

WeldController::WeldController(const FetchModel& model, const WeldConfig& config,
                               double physics_step_s, const SimTK::State& reference)
    : model_(model), config_(config), step_s_(physics_step_s) {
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
  MassMatrix(reference, m);
  for (int i = 0; i < kN; ++i) m[i][i] += i < kArmJoints ? armature_[i] : kMuJoCoFingerArmature;
  Cholesky(m);
  ComputeJointFrames(model_, reference, frames_);
  double jac[6][kN];
  Jacobian(reference, frames_, FetchModel::GripperLinkCom(), jac);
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

void WeldController::MassMatrix(const SimTK::State& state, double (&m)[kN][kN]) const {
  JointFrames frames;
  ComputeJointFrames(model_, state, frames);

  // Body spatial inertias about the Ground origin, then composites from the tip.
  SpatialInertia body[kN];
  for (int b = 0; b < kN; ++b) {
    const SimTK::Transform& x = model_.robot_body(b).getBodyTransform(state);
    const BodyMass& bm = model_.robot_mass(b);
    const Mat33 r = x.R().asMat33();
    const Vec3 c = x.p() + r * bm.com_m;
    const Mat33 cx = Cross(c);
    body[b].rotational = r * bm.central_inertia * ~r - bm.mass_kg * cx * cx;
    body[b].coupling = bm.mass_kg * cx;
    body[b].mass = bm.mass_kg;
  }
  SpatialInertia composite[kArmJoints];
  composite[kArmJoints - 1] = body[kGripperBody];
  composite[kArmJoints - 1].Add(body[kRightFinger]);
  composite[kArmJoints - 1].Add(body[kLeftFinger]);
  for (int j = kArmJoints - 2; j >= 0; --j) {
    composite[j] = body[j];
    composite[j].Add(composite[j + 1]);
  }

  // Motion axes about the Ground origin: a pin (a, o × a), a slider (0, s).
  Vec3 s_w[kN], s_v[kN];
  for (int j = 0; j < kArmJoints; ++j) {
    s_w[j] = frames.axis[j];
    s_v[j] = frames.origin[j] % frames.axis[j];
  }
  for (int f : {kRightFinger, kLeftFinger}) {
    s_w[f] = Vec3(0);
    s_v[f] = frames.axis[f];
  }

  // M_ij = S_iᵀ I_c(j) S_j for joint i at or above joint j (composite-rigid-body algorithm);
  // the two fingers are not each other's ancestors.
  for (int j = 0; j < kN; ++j) {
    const SpatialInertia& inertia = j < kArmJoints ? composite[j] : body[j];
    Vec3 h_w, h_v;
    inertia.Apply(s_w[j], s_v[j], h_w, h_v);
    const int last = j < kArmJoints ? j : kArmJoints - 1;
    for (int i = 0; i <= last; ++i) {
      m[i][j] = m[j][i] = SimTK::dot(s_w[i], h_w) + SimTK::dot(s_v[i], h_v);
    }
    if (j >= kArmJoints) m[j][j] = SimTK::dot(s_v[j], h_v);
  }
  m[kRightFinger][kLeftFinger] = m[kLeftFinger][kRightFinger] = 0;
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

void WeldController::Solve(const SimTK::State& state, const WeldTarget& target,
                           const double* excluded_tau, double* udot) {
  // f = M·udot_sb: the net generalized force Simbody's rigid-body dynamics responded to.
  double m[kN][kN];
  MassMatrix(state, m);
  double f[kN];
  for (int i = 0; i < kN; ++i) {
    double s = 0;
    for (int j = 0; j < kN; ++j) s += m[i][j] * udot[j];
    f[i] = s;
  }

  // Gripper frame kinematics.
  ComputeJointFrames(model_, state, frames_);
  double jac[6][kN];
  Jacobian(state, frames_, FetchModel::GripperOffset(), jac);
  const SimTK::MobilizedBody& gripper = model_.robot_body(kGripperBody);
  const SimTK::Transform& x = gripper.getBodyTransform(state);
  const SimTK::SpatialVec& vel = gripper.getBodyVelocity(state);
  const Vec3 offset = x.R() * FetchModel::GripperOffset();
  const Vec3& w = vel[0];
  const Vec3 p = x.p() + offset;
  const Vec3 v = vel[1] + w % offset;

  // M_a = M + armature; Φ = M_a⁻¹ Jᵀ; A = J Φ.
  double ma[kN][kN];
  std::copy(&m[0][0], &m[0][0] + kN * kN, &ma[0][0]);
  for (int i = 0; i < kN; ++i) ma[i][i] += armature_[i];
  Cholesky(ma);
  double phi[kN][6];
  for (int r = 0; r < 6; ++r) {
    double col[kN];
    for (int i = 0; i < kN; ++i) col[i] = jac[r][i];
    CholeskySolve(ma, col);
    for (int i = 0; i < kN; ++i) phi[i][r] = col[i];
  }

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

  // (A + R) F = a_ref − a0, with a0 = J M_a⁻¹ f_model = Φᵀ f_model.
  double lhs[6][6], rhs[6];
  for (int i = 0; i < 6; ++i) {
    double a0 = 0;
    for (int k = 0; k < kN; ++k) a0 += phi[k][i] * (f[k] - excluded_tau[k]);
    rhs[i] = -damping_ * vc[i] - stiffness_ * imp * r[i] - a0;
    for (int j = 0; j < 6; ++j) {
      double s = 0;
      for (int k = 0; k < kN; ++k) s += jac[i][k] * phi[k][j];
      lhs[i][j] = s;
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

}  // namespace im3hrl::sim
