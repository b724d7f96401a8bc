// sim/scene_state.h — what the task layer reads from the simulated scene after a step.
// Everything in world coordinates, SI units; the physics layer fills it, the Modular Goal Fetch
// Arm task turns it into observations. Keeping this boundary makes the task logic testable
// without a physics engine.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace im3hrl::sim {

struct CubeState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // centre (the reference's site)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // body to world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

struct SceneState {
  Eigen::Vector3d grip_position = Eigen::Vector3d::Zero();  // the robot0:grip site
  Eigen::Vector3d grip_velocity = Eigen::Vector3d::Zero();
  std::array<double, 2> finger_position{};  // right, left (the reference's order)
  std::array<double, 2> finger_velocity{};
  std::vector<CubeState> cubes;  // the simulated cubes, object0 first
};

}  // namespace im3hrl::sim
