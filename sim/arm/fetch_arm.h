// sim/arm/fetch_arm.h — the Fetch arm with its table and cubes on Simbody 3.7.
// FetchArm is built once from its config (the model, the reference setup settle, the
// controller's constants) and then only steps states: ArmState is everything that affects
// the future, so copying it is a snapshot and restoring it replays bit for bit. An env step
// is `substeps` fixed physics steps of semi-explicit Euler (20 × 2 ms = 0.04 s) under the
// MuJoCo-like mocap weld (target re-snapped to the gripper pose + 0.05·a every env step) and
// position-controlled fingers. Step allocates nothing once a state has been stepped once.
// One FetchArm per thread: Step and BodyPoses use a scratch Simbody State inside.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/arm/arm_state.h"
#include "sim/arm/fetch_arm_config.h"

namespace im3hrl::sim::arm {

// A cube resting on the table top at (x, y), rotated by yaw about the vertical.
struct CubePlacement {
  double x_m = 0;
  double y_m = 0;
  double yaw_rad = 0;
};

// The 7 arm joints in q order (shoulder_pan … wrist_roll) and their reference ranges; the
// three roll joints are unlimited. Limits are penalty stops the weld does not see.
struct ArmJointLimit {
  const char* name;
  bool limited;
  double lower_rad, upper_rad;
};
const std::array<ArmJointLimit, 7>& ArmJointLimits();

struct BodyPose {
  Vec3d position_m{};
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
};

// The collision and drawing geometry of the robot bodies that BodyPoses places, in each body's
// own frame: what a renderer needs without reaching into the model (arm/internal/).
struct BodyGeometry {
  int gripper_body = 0;                // index in BodyPoses' robot list
  std::array<int, 2> finger_bodies{};  // right, left
  std::vector<Vec3d> joint_offsets_m;  // joint j's origin in body j − 1's frame (j ≥ 1)
  Vec3d palm_center_m{}, palm_half_extent_m{};
  std::array<Vec3d, 2> pad_centers_m{};  // per finger, in its body frame
  Vec3d pad_half_extent_m{};
};

class FetchArm {
 public:
  explicit FetchArm(const FetchArmConfig& config = {});  // throws ConfigError on bad config
  ~FetchArm();
  FetchArm(const FetchArm&) = delete;
  FetchArm& operator=(const FetchArm&) = delete;

  const FetchArmConfig& config() const;
  int num_cubes() const;

  // The arm as the reference's _env_setup leaves it (10 env steps toward the fixed setup
  // target, docs/physics.md), the cubes at rest on the table at `cubes` (one per cube),
  // no contact history, time 0. Cheap: copies a prebuilt state, no simulation.
  ArmState Reset(const std::vector<CubePlacement>& cubes) const;

  // One env step; the action is clipped to [−1, 1] (std::invalid_argument if not finite).
  // Deterministic: the same state and action give bit-identical results.
  void Step(const Action& action, ArmState& state);

  // Teleports cube `cube` (quaternion w, x, y, z; velocities in Ground) and forgets its
  // contact history.
  void SetCubePose(ArmState& state, int cube, const Vec3d& position_m,
                   const std::array<double, 4>& orientation, const Vec3d& velocity_mps = {},
                   const Vec3d& angular_velocity_radps = {}) const;

  // g0: the grip site after the setup settle, ≈ (1.3419, 0.7491, 0.5347).
  const Vec3d& initial_grip_position() const;
  // z of a cube centre at rest on the table (top + half size − static penetration).
  double cube_rest_height_m() const;

  // The 9 robot bodies (7 arm links, the gripper merged into the last, right and left
  // finger) and the cubes, in Ground, for rendering.
  void BodyPoses(const ArmState& state, std::vector<BodyPose>& robot, std::vector<BodyPose>& cubes);

  static const BodyGeometry& Geometry();

  // Contact pairs in ArmState::contacts order, e.g. "right_pad/cube0".
  const std::vector<std::string>& contact_pair_names() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace im3hrl::sim::arm
