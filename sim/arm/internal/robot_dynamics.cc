#include "sim/arm/internal/robot_dynamics.h"

namespace im3hrl::sim::arm::internal {
namespace {

using SimTK::Mat33;
using SimTK::Vec3;

constexpr int kN = kRobotBodies;
constexpr double kGravity_mps2 = 9.81;

Mat33 Cross(const Vec3& c) { return Mat33(0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0); }

// A spatial motion (ω, v of the point at the Ground origin) or force (moment about the
// origin, force) vector.
struct Spatial {
  Vec3 angular{0};
  Vec3 linear{0};
  Spatial operator+(const Spatial& o) const { return {angular + o.angular, linear + o.linear}; }
  Spatial operator*(double s) const { return {angular * s, linear * s}; }
  double Dot(const Spatial& o) const {
    return SimTK::dot(angular, o.angular) + SimTK::dot(linear, o.linear);
  }
};

// Motion × motion and motion × force cross products (Featherstone's ×, ×*).
Spatial CrossMotion(const Spatial& m, const Spatial& x) {
  return {m.angular % x.angular, m.angular % x.linear + m.linear % x.angular};
}
Spatial CrossForce(const Spatial& m, const Spatial& f) {
  return {m.angular % f.angular + m.linear % f.linear, m.angular % f.linear};
}

// Spatial inertia about the Ground origin: [[I_c − m [c]×², m [c]×], [−m [c]×, m 1]].
struct SpatialInertia {
  Mat33 rotational{0};
  Mat33 coupling{0};  // m [c]×
  double mass = 0;

  void Add(const SpatialInertia& o) {
    rotational += o.rotational;
    coupling += o.coupling;
    mass += o.mass;
  }
  Spatial Apply(const Spatial& v) const {
    return {rotational * v.angular + coupling * v.linear, mass * v.linear - coupling * v.angular};
  }
};

void BodyInertias(const FetchModel& model, const SimTK::State& state, SpatialInertia (&out)[kN]) {
  for (int b = 0; b < kN; ++b) {
    const SimTK::Transform& x = model.robot_body(b).getBodyTransform(state);
    const BodyMass& bm = model.robot_mass(b);
    const Mat33 r = x.R().asMat33();
    const Vec3 c = x.p() + r * bm.com_m;
    const Mat33 cx = Cross(c);
    out[b].rotational = r * bm.central_inertia * ~r - bm.mass_kg * cx * cx;
    out[b].coupling = bm.mass_kg * cx;
    out[b].mass = bm.mass_kg;
  }
}

// Motion axes about the Ground origin: a pin (a, o × a), a slider (0, s).
void MotionAxes(const JointFrames& frames, Spatial (&s)[kN]) {
  for (int j = 0; j < kArmJoints; ++j) s[j] = {frames.axis[j], frames.origin[j] % frames.axis[j]};
  for (int f : {kRightFinger, kLeftFinger}) s[f] = {Vec3(0), frames.axis[f]};
}

// M_ij = S_iᵀ I_c(j) S_j for joint i at or above joint j (composite-rigid-body algorithm);
// all 9 bodies hang below the 7 pins, and the two fingers are not each other's ancestors.
void CompositeRigidBody(const SpatialInertia (&body)[kN], const Spatial (&s)[kN],
                        double (&m)[kN][kN]) {
  SpatialInertia composite[kArmJoints];
  composite[kArmJoints - 1] = body[kGripperBody];
  composite[kArmJoints - 1].Add(body[kRightFinger]);
  composite[kArmJoints - 1].Add(body[kLeftFinger]);
  for (int j = kArmJoints - 2; j >= 0; --j) {
    composite[j] = body[j];
    composite[j].Add(composite[j + 1]);
  }
  for (int j = 0; j < kN; ++j) {
    const Spatial h = (j < kArmJoints ? composite[j] : body[j]).Apply(s[j]);
    const int last = j < kArmJoints ? j : kArmJoints - 1;
    for (int i = 0; i <= last; ++i) m[i][j] = m[j][i] = s[i].Dot(h);
    if (j >= kArmJoints) m[j][j] = s[j].Dot(h);
  }
  m[kRightFinger][kLeftFinger] = m[kLeftFinger][kRightFinger] = 0;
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
  for (int j = 0; j < kArmJoints; ++j) {
    const Vec3 moment = torque + (body_origin - frames.origin[j]) % force;
    tau[j] += SimTK::dot(frames.axis[j], moment);
  }
  if (body == kRightFinger || body == kLeftFinger) {
    tau[body] += SimTK::dot(frames.axis[body], force);
  }
}

void RobotDynamics::MassMatrix(const SimTK::State& state, double (&m)[kN][kN]) const {
  JointFrames frames;
  ComputeJointFrames(model_, state, frames);
  SpatialInertia body[kN];
  BodyInertias(model_, state, body);
  Spatial s[kN];
  MotionAxes(frames, s);
  CompositeRigidBody(body, s, m);
}

void RobotDynamics::MassAndBias(const SimTK::State& state, const JointFrames& frames,
                                double (&m)[kN][kN], double (&bias)[kN]) const {
  SpatialInertia body[kN];
  BodyInertias(model_, state, body);
  Spatial s[kN];
  MotionAxes(frames, s);
  CompositeRigidBody(body, s, m);

  // Recursive Newton–Euler with udot = 0; Ground accelerates upward at g, which is how
  // gravity enters every body's inertial force.
  const double* u = &state.getU()[0];
  Spatial v[kN], a[kN], f[kN];
  const Spatial ground_v;
  const Spatial ground_a{Vec3(0), Vec3(0, 0, kGravity_mps2)};
  for (int j = 0; j < kN; ++j) {
    const int parent = j == 0 ? -1 : (j < kArmJoints ? j - 1 : kGripperBody);
    const Spatial& vp = parent < 0 ? ground_v : v[parent];
    const Spatial& ap = parent < 0 ? ground_a : a[parent];
    const Spatial joint_v = s[j] * u[j];
    v[j] = vp + joint_v;
    a[j] = ap + CrossMotion(v[j], joint_v);
    f[j] = body[j].Apply(a[j]) + CrossForce(v[j], body[j].Apply(v[j]));
  }
  for (int fi : {kRightFinger, kLeftFinger}) {
    bias[fi] = s[fi].Dot(f[fi]);
    f[kGripperBody] = f[kGripperBody] + f[fi];
  }
  for (int j = kArmJoints - 1; j >= 0; --j) {
    bias[j] = s[j].Dot(f[j]);
    if (j > 0) f[j - 1] = f[j - 1] + f[j];
  }
}

}  // namespace im3hrl::sim::arm::internal
