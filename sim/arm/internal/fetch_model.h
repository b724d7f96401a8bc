// sim/arm/internal/fetch_model.h — internal: the Fetch arm, its table and the cubes as a Simbody
// system. Base, torso (at q = 0) and head are merged into Ground; the 7 arm pins carry the MuJoCo
// inertials (docs/physics.md); wrist_roll and gripper_link are one body; two sliders
// carry the fingers. Cubes are Free bodies. Joint armature is not a rigid-body inertia (a
// rigid body cannot hold inertia about one axis only), so it is not in the Simbody bodies:
// the WeldController adds it to the robot's mass matrix, as MuJoCo does. The stepper uses
// Simbody for kinematics (realize to Velocity, N(q)); gravity and one Force::Custom that adds
// the buffered forces are kept so that tests can check our dynamics against Simbody's.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "Simbody.h"
#include "sim/arm/fetch_arm_config.h"

namespace im3hrl::sim::arm::internal {

inline constexpr int kArmJoints = 7;
inline constexpr int kRobotBodies = 9;  // 7 arm links, then the right and left finger
inline constexpr int kGripperBody = 6;  // wrist_roll_link merged with gripper_link
inline constexpr int kRightFinger = 7;
inline constexpr int kLeftFinger = 8;

struct ArmJointSpec {
  const char* name;
  double offset_m[3];  // joint origin in the parent body frame
  int axis;            // 0, 1, 2: hinge about the body's x, y, z axis
  bool limited;
  double lower_rad, upper_rad;
  double armature_kgm2, damping_nms, stiffness_nm;
};

// The 7 arm joints, shoulder_pan first; shoulder_pan's offset is its origin in Ground.
const std::array<ArmJointSpec, kArmJoints>& ArmJoints();

// Mass properties as the controller's own mass-matrix code needs them.
struct BodyMass {
  double mass_kg = 0;
  SimTK::Vec3 com_m{0};          // in the body frame
  SimTK::Mat33 central_inertia;  // about the COM, body frame
};

class FetchModel {
 public:
  explicit FetchModel(const FetchArmConfig& config);
  FetchModel(const FetchModel&) = delete;
  FetchModel& operator=(const FetchModel&) = delete;

  // Geometry fixed by the reference model (gripper frame and grip site on the gripper body).
  static SimTK::Vec3 GripperOffset() { return {0.1664, 0, 0}; }
  static SimTK::Vec3 GripSite() { return {0.1864, 0, 0}; }
  static SimTK::Vec3 GripperLinkCom() { return {0.1664 - 0.09, -0.0001, -0.0017}; }
  static SimTK::Vec3 PadHalfExtent() { return {0.0385, 0.007, 0.0135}; }
  static SimTK::Vec3 PadCenter(int finger) {  // in the finger body frame
    return {0, finger == kRightFinger ? -0.008 : 0.008, 0};
  }
  static SimTK::Vec3 PalmHalfExtent() { return {0.061, 0.063, 0.0398}; }  // gripper_link mesh
  static SimTK::Vec3 PalmCenter() { return {0.1664 - 0.093, 0, 0}; }      // bounding box
  static constexpr double kFingerMax_m = 0.05;

  const FetchArmConfig& config() const { return config_; }
  SimTK::MultibodySystem& system() { return system_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  const SimTK::MobilizedBody& robot_body(int i) const {
    return matter_.getMobilizedBody(robot_[i]);
  }
  const SimTK::MobilizedBody& cube_body(int i) const { return matter_.getMobilizedBody(cubes_[i]); }
  SimTK::MobilizedBodyIndex robot_index(int i) const { return robot_[i]; }
  SimTK::MobilizedBodyIndex cube_index(int i) const { return cubes_[i]; }
  int num_cubes() const { return static_cast<int>(cubes_.size()); }
  const BodyMass& robot_mass(int i) const { return robot_mass_[i]; }
  // Unit joint axis in the body frame: x, y or z for the pins, ±y for the fingers.
  const SimTK::Vec3& joint_axis(int i) const { return joint_axis_[i]; }
  // Indices into the State's q and u: robot dof i is q[i], u[i]; cube c starts at these.
  int cube_q(int c) const { return cube_q_[c]; }
  int cube_u(int c) const { return cube_u_[c]; }
  int nq() const { return nq_; }
  int nu() const { return nu_; }

  // The stepper's scratch for body and mobility forces; the Force::Custom adds them on a
  // realize(Dynamics), which only the tests that compare against Simbody do.
  SimTK::Vector_<SimTK::SpatialVec>& body_forces() { return body_forces_; }
  SimTK::Vector& mobility_forces() { return mobility_forces_; }

  // The default state after realizeTopology (all q = 0, cubes at the origin).
  const SimTK::State& default_state() const { return default_state_; }

 private:
  FetchArmConfig config_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::array<SimTK::MobilizedBodyIndex, kRobotBodies> robot_;
  std::vector<SimTK::MobilizedBodyIndex> cubes_;
  std::array<BodyMass, kRobotBodies> robot_mass_;
  std::array<SimTK::Vec3, kRobotBodies> joint_axis_;
  std::vector<int> cube_q_, cube_u_;
  int nq_ = 0, nu_ = 0;
  SimTK::Vector_<SimTK::SpatialVec> body_forces_;
  SimTK::Vector mobility_forces_;
  SimTK::State default_state_;
};

}  // namespace im3hrl::sim::arm::internal
