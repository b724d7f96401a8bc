#include "sim/arm/internal/fetch_model.h"

#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::sim::arm::internal {
namespace {

using SimTK::Inertia;
using SimTK::MassProperties;
using SimTK::Mat33;
using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

// A MuJoCo <inertial>: mass, COM and principal axes (quaternion w, x, y, z) in the body frame.
struct Inertial {
  double mass;
  double pos[3];
  double quat[4];
  double diag[3];
};

// docs/physics.md (Gymnasium-Robotics robot.xml), arm links in chain order.
constexpr Inertial kArmInertials[kArmJoints] = {
    {2.5587, {0.0927, -0.0056, 0.0564}, {-0.1364, 0.7624, -0.1562, 0.613}, {0.009, 0.0086, 0.0041}},
    {2.6615, {0.1432, 0.0072, -0.0001}, {0.4382, 0.4382, 0.555, 0.555}, {0.0116, 0.0112, 0.0023}},
    {2.3311, {0.1165, 0.0014, 0}, {-0.0136, 0.707, 0.0136, 0.707}, {0.0047, 0.0045, 0.0019}},
    {2.1299, {0.1279, 0.0073, 0}, {0.4332, 0.4332, 0.5589, 0.5589}, {0.0086, 0.0084, 0.002}},
    {1.6563, {0.1097, -0.0266, 0}, {-0.0715, 0.7035, 0.0715, 0.7035}, {0.0035, 0.0031, 0.0015}},
    {1.725, {0.0882, 0.0009, -0.0001}, {0.4895, 0.4895, 0.5103, 0.5103}, {0.0042, 0.0042, 0.0018}},
    {0.1354, {0.0095, 0.0004, -0.0002}, {1, 0, 0, 0}, {0.0001, 0.0001, 0.0001}},
};
// gripper_link, 0.1664 along the wrist_roll x axis, merged into the wrist_roll body.
constexpr Inertial kGripperInertial = {
    1.5175, {-0.09, -0.0001, -0.0017}, {0, 0.7071, 0, 0.7071}, {0.0024, 0.0019, 0.0013}};
constexpr Inertial kFingerInertial = {4, {-0.01, 0, 0}, {1, 0, 0, 0}, {0.1, 0.1, 0.1}};

// The shoulder_pan origin with the base slides at (0.405, 0.48, 0) and the torso at q = 0.
constexpr std::array<ArmJointSpec, kArmJoints> kArmJointSpecs = {{
    {"shoulder_pan", {0.7245, 0.7441, 0.726}, 2, true, -1.6056, 1.6056, 1, 50, 0},
    {"shoulder_lift", {0.117, 0, 0.06}, 1, true, -1.221, 1.518, 1, 50, 0},
    {"upperarm_roll", {0.219, 0, 0}, 0, false, 0, 0, 1, 50, 0},
    {"elbow_flex", {0.133, 0, 0}, 1, true, -2.251, 2.251, 1, 50, 0},
    {"forearm_roll", {0.197, 0, 0}, 0, false, 0, 0, 2.7538, 3.5247, 10},
    {"wrist_flex", {0.1245, 0, 0}, 1, true, -2.16, 2.16, 1, 50, 0},
    {"wrist_roll", {0.1385, 0, 0}, 0, false, 0, 0, 1, 50, 0},
}};

Mat33 Symmetrized(const Mat33& m) { return 0.5 * (m + ~m); }

// (SimTK's scalar-diagonal and row-view code trips GCC 12's -Warray-bounds at -O3, so these
// small matrices are built element by element.)
Mat33 Diagonal(const Vec3& d) { return Mat33(d[0], 0, 0, 0, d[1], 0, 0, 0, d[2]); }

// |c|² 1 − c cᵀ: the parallel-axis term per unit mass.
Mat33 ParallelAxis(const Vec3& c) {
  const double n = c.normSqr();
  return Mat33(n - c[0] * c[0], -c[0] * c[1], -c[0] * c[2], -c[1] * c[0], n - c[1] * c[1],
               -c[1] * c[2], -c[2] * c[0], -c[2] * c[1], n - c[2] * c[2]);
}

// Inertia about the body origin of an inertial given in a frame offset by `shift` from it.
Mat33 InertiaAboutOrigin(const Inertial& in, const Vec3& shift, Vec3& com) {
  const double n = std::sqrt(in.quat[0] * in.quat[0] + in.quat[1] * in.quat[1] +
                             in.quat[2] * in.quat[2] + in.quat[3] * in.quat[3]);
  const Rotation r(
      SimTK::Quaternion(in.quat[0] / n, in.quat[1] / n, in.quat[2] / n, in.quat[3] / n));
  const Mat33 rm = r.asMat33();
  const Mat33 central = rm * Diagonal(Vec3(in.diag[0], in.diag[1], in.diag[2])) * ~rm;
  com = shift + Vec3(in.pos[0], in.pos[1], in.pos[2]);
  // Parallel-axis shift to the origin: I_O = I_C + m (|c|² 1 − c cᵀ).
  const Mat33 shift_term = in.mass * (ParallelAxis(com));
  return central + shift_term;
}

// A Pin or Slider acts along the z (Pin) or x (Slider) axis of its frames; this rotation maps
// that axis onto the requested body axis.
Rotation PinFrame(int axis) {
  if (axis == 0) return Rotation(Mat33(0, 0, 1, 0, 1, 0, -1, 0, 0), true);  // +90° about y
  if (axis == 1) return Rotation(Mat33(1, 0, 0, 0, 0, 1, 0, -1, 0), true);  // −90° about x
  return Rotation(Mat33(1, 0, 0, 0, 1, 0, 0, 0, 1), true);
}

// ±90° about z: a slider's x axis onto ±y.
Rotation SliderFrame(double side) {
  return Rotation(Mat33(0, -side, 0, side, 0, 0, 0, 0, 1), true);
}

// A Force::Custom that adds precomputed forces: the stepper computes contact and joint forces
// itself (once per physics step, so stateful friction stays well defined, pitfall 7), and
// Simbody only runs the forward dynamics.
class InjectedForces : public SimTK::Force::Custom::Implementation {
 public:
  InjectedForces(const SimTK::Vector_<SimTK::SpatialVec>* body, const SimTK::Vector* mobility)
      : body_(body), mobility_(mobility) {}
  void calcForce(const SimTK::State& /*state*/, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const int nb = body_->size();
    const SimTK::SpatialVec* in = &(*body_)[0];
    SimTK::SpatialVec* out = &body_forces[0];
    for (int i = 0; i < nb; ++i) out[i] += in[i];
    const int nu = mobility_->size();
    const double* m_in = &(*mobility_)[0];
    double* m_out = &mobility_forces[0];
    for (int i = 0; i < nu; ++i) m_out[i] += m_in[i];
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& /*state*/) const override { return 0; }

 private:
  const SimTK::Vector_<SimTK::SpatialVec>* body_;
  const SimTK::Vector* mobility_;
};

}  // namespace

const std::array<ArmJointSpec, kArmJoints>& ArmJoints() { return kArmJointSpecs; }

FetchModel::FetchModel(const FetchArmConfig& config)
    : config_(config), matter_(system_), forces_(system_) {
  config_.Validate();
  SimTK::Force::Gravity(forces_, matter_, -SimTK::ZAxis, 9.81);

  // Arm chain.
  MobilizedBody* parent = &matter_.updGround();
  for (int j = 0; j < kArmJoints; ++j) {
    const ArmJointSpec& spec = kArmJointSpecs[j];
    Vec3 com;
    Mat33 about_origin = InertiaAboutOrigin(kArmInertials[j], Vec3(0), com);
    double mass = kArmInertials[j].mass;
    if (j == kGripperBody) {
      Vec3 gripper_com;
      const Mat33 gripper = InertiaAboutOrigin(kGripperInertial, GripperOffset(), gripper_com);
      com = (mass * com + kGripperInertial.mass * gripper_com) / (mass + kGripperInertial.mass);
      mass += kGripperInertial.mass;
      about_origin += gripper;
    }
    about_origin = Symmetrized(about_origin);
    BodyMass& bm = robot_mass_[j];
    bm.mass_kg = mass;
    bm.com_m = com;
    bm.central_inertia = Symmetrized(about_origin - mass * (ParallelAxis(com)));
    joint_axis_[j] = Vec3(0);
    joint_axis_[j][spec.axis] = 1;

    const SimTK::Body::Rigid body(MassProperties(mass, com, Inertia(about_origin)));
    const Rotation frame = PinFrame(spec.axis);
    const Vec3 offset(spec.offset_m[0], spec.offset_m[1], spec.offset_m[2]);
    MobilizedBody::Pin pin(*parent, Transform(frame, offset), body, Transform(frame, Vec3(0)));
    robot_[j] = pin.getMobilizedBodyIndex();
    parent = &matter_.updMobilizedBody(robot_[j]);
  }

  // Fingers: sliders along ±y of the gripper frame, at (0, ±0.0159, 0) from its origin.
  for (int f : {kRightFinger, kLeftFinger}) {
    const double side = f == kRightFinger ? 1.0 : -1.0;
    Vec3 com;
    const Mat33 about_origin = Symmetrized(InertiaAboutOrigin(kFingerInertial, Vec3(0), com));
    BodyMass& bm = robot_mass_[f];
    bm.mass_kg = kFingerInertial.mass;
    bm.com_m = com;
    bm.central_inertia = Symmetrized(about_origin - bm.mass_kg * (ParallelAxis(com)));
    joint_axis_[f] = Vec3(0, side, 0);
    const SimTK::Body::Rigid body(MassProperties(bm.mass_kg, com, Inertia(about_origin)));
    const Rotation frame = SliderFrame(side);
    MobilizedBody::Slider slider(*parent,
                                 Transform(frame, GripperOffset() + Vec3(0, side * 0.0159, 0)),
                                 body, Transform(frame, Vec3(0)));
    robot_[f] = slider.getMobilizedBodyIndex();
  }

  // Cubes: free bodies with the inertia of a uniform cube.
  const double s = 2 * config_.cube_half_size_m;
  const double cube_inertia = config_.cube_mass_kg * s * s / 6;
  for (int c = 0; c < config_.num_cubes; ++c) {
    const SimTK::Body::Rigid body(
        MassProperties(config_.cube_mass_kg, Vec3(0), Inertia(cube_inertia)));
    MobilizedBody::Free free(matter_.updGround(), Transform(), body, Transform());
    cubes_.push_back(free.getMobilizedBodyIndex());
  }

  body_forces_.resize(matter_.getNumBodies());
  body_forces_.setToZero();
  SimTK::Force::Custom(forces_, new InjectedForces(&body_forces_, &mobility_forces_));

  default_state_ = system_.realizeTopology();
  nq_ = default_state_.getNQ();
  nu_ = default_state_.getNU();
  mobility_forces_.resize(nu_);
  mobility_forces_.setToZero();
  for (int i = 0; i < kRobotBodies; ++i) {
    IM3HRL_DEMAND(robot_body(i).getFirstQIndex(default_state_) == i &&
                      robot_body(i).getFirstUIndex(default_state_) == i,
                  "robot dof " << i << " is not q[" << i << "], u[" << i << "]");
  }
  for (int c = 0; c < num_cubes(); ++c) {
    cube_q_.push_back(cube_body(c).getFirstQIndex(default_state_));
    cube_u_.push_back(cube_body(c).getFirstUIndex(default_state_));
  }
}

}  // namespace im3hrl::sim::arm::internal
