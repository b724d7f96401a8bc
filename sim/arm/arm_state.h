// sim/arm/arm_state.h — everything about one moment of the Fetch arm scene, as plain data.
// ArmState holds all that affects the future (Simbody q, u, t and the contact history), so
// copying it is a snapshot and stepping a copy replays bit for bit. It also carries the last
// control inputs and an observation computed from q and u after every Reset and Step, so that
// readers need no simulator.
#pragma once

#include <array>
#include <vector>

#include "sim/arm/internal/contact_state.h"

namespace im3hrl::sim::arm {

using Vec3d = std::array<double, 3>;
using Action = std::array<double, 4>;  // Δx, Δy, Δz of the gripper target (× 0.05 m), fingers

struct CubeKinematics {
  Vec3d position_m{};
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, body axes = columns
  Vec3d velocity_mps{};
  Vec3d angular_velocity_radps{};  // in Ground
};

// What an environment may read: the MuJoCo env's quantities, in world coordinates.
struct ArmObservation {
  Vec3d grip_position_m{};  // site robot0:grip
  Vec3d grip_velocity_mps{};
  std::array<double, 2> finger_position_m{};  // right, left (MuJoCo's robot_qpos[-2:])
  std::array<double, 2> finger_velocity_mps{};
  Vec3d gripper_position_m{};                   // gripper_link origin (the weld point)
  std::array<double, 4> gripper_orientation{};  // quaternion w, x, y, z
  std::vector<CubeKinematics> cubes;

  // Distance between the inner pad faces (0.0018 m when closed).
  double finger_opening_m() const;
};

struct ArmState {
  double time_s = 0;
  std::vector<double> q;  // Simbody layout: arm 0..6, fingers 7..8, then 7 per cube (quat, xyz)
  std::vector<double> u;  // arm 0..6, fingers 7..8, then 6 per cube (ω, v in Ground)
  std::vector<internal::ContactPairState> contacts;  // one per contact pair, FetchArm's pair order

  // Control inputs of the last env step (re-derived from the action at every step).
  Vec3d target_position_m{};
  std::array<double, 4> target_orientation{1, 0, 0, 0};
  std::array<double, 2> finger_command_m{};

  ArmObservation observation;

  // True when q, u, t and the contact history are identical, bit for bit.
  bool SameDynamics(const ArmState& other) const;
};

}  // namespace im3hrl::sim::arm
