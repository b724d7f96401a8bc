#include "sim/arm/fetch_arm_config.h"

#include <cmath>
#include <string>

#include "engine/core/check.h"

namespace im3hrl::sim::arm {
namespace {

using engine::ConfigError;
using engine::Require;

// Validates a nested table and names its keys from the parent ("table.center_m").
template <typename Config>
void ValidateNested(const Config& config, const std::string& prefix) {
  try {
    config.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(prefix + e.key(), e.value(), e.problem());
  }
}

void RequirePositive(double value, const char* key) {
  Require(std::isfinite(value) && value > 0, key, value, "must be a positive number");
}

void RequireNonNegative(double value, const char* key) {
  Require(std::isfinite(value) && value >= 0, key, value, "must be a non-negative number");
}

}  // namespace

void TableConfig::Validate() const {
  Require(center_m.size() == 3, "center_m", center_m.size(), "must have 3 entries (x, y, z)");
  Require(half_extent_m.size() == 3, "half_extent_m", half_extent_m.size(), "must have 3 entries");
  for (double c : center_m) Require(std::isfinite(c), "center_m", c, "must be finite");
  for (double h : half_extent_m) RequirePositive(h, "half_extent_m");
}

void ContactMaterial::Validate() const {
  RequirePositive(stiffness_n_per_m, "stiffness_n_per_m");
  RequireNonNegative(damping_ns_per_m, "damping_ns_per_m");
  RequireNonNegative(friction, "friction");
  RequirePositive(tangential_stiffness_n_per_m, "tangential_stiffness_n_per_m");
  RequireNonNegative(tangential_damping_ns_per_m, "tangential_damping_ns_per_m");
}

void ContactConfig::Validate() const {
  ValidateNested(pad_cube, "pad_cube.");
  ValidateNested(cube_cube, "cube_cube.");
  ValidateNested(table, "table.");
  RequirePositive(edge_ramp_m, "edge_ramp_m");
  RequireNonNegative(axis_hysteresis_m, "axis_hysteresis_m");
  Require(axis_hysteresis_ratio >= 1.0, "axis_hysteresis_ratio", axis_hysteresis_ratio,
          "must be at least 1");
}

void WeldConfig::Validate() const {
  RequirePositive(time_constant_s, "time_constant_s");
  RequirePositive(damping_ratio, "damping_ratio");
  Require(impedance_min > 0 && impedance_min < 1, "impedance_min", impedance_min,
          "must lie in (0, 1)");
  Require(impedance_max >= impedance_min && impedance_max < 1, "impedance_max", impedance_max,
          "must lie in [impedance_min, 1)");
  RequirePositive(impedance_width_m, "impedance_width_m");
  Require(impedance_midpoint > 0 && impedance_midpoint < 1, "impedance_midpoint",
          impedance_midpoint, "must lie in (0, 1)");
  Require(impedance_power >= 1, "impedance_power", impedance_power, "must be at least 1");
}

void FingerConfig::Validate() const {
  RequirePositive(servo_stiffness_n_per_m, "servo_stiffness_n_per_m");
  RequireNonNegative(servo_damping_ns_per_m, "servo_damping_ns_per_m");
  RequirePositive(command_max_m, "command_max_m");
  RequireNonNegative(mimic_stiffness_n_per_m, "mimic_stiffness_n_per_m");
  RequireNonNegative(mimic_damping_ns_per_m, "mimic_damping_ns_per_m");
  RequirePositive(limit_stiffness_n_per_m, "limit_stiffness_n_per_m");
  RequireNonNegative(limit_damping_ns_per_m, "limit_damping_ns_per_m");
}

void FetchArmConfig::Validate() const {
  Require(num_cubes >= 0 && num_cubes <= 8, "num_cubes", num_cubes, "must lie in [0, 8]");
  RequirePositive(cube_half_size_m, "cube_half_size_m");
  RequirePositive(cube_mass_kg, "cube_mass_kg");
  Require(std::isfinite(physics_step_s) && physics_step_s > 0 && physics_step_s <= 0.005,
          "physics_step_s", physics_step_s,
          "must lie in (0, 0.005]; the contact gains are tuned for 2 ms (docs/physics.md)");
  Require(substeps >= 1, "substeps", substeps, "must be at least 1");
  RequirePositive(action_scale_m, "action_scale_m");
  RequirePositive(joint_limit_stiffness_nm_per_rad, "joint_limit_stiffness_nm_per_rad");
  RequireNonNegative(joint_limit_damping_nms_per_rad, "joint_limit_damping_nms_per_rad");
  Require(setup_env_steps >= 0, "setup_env_steps", setup_env_steps, "must be >= 0");
  Require(std::isfinite(gripper_extra_height_m), "gripper_extra_height_m", gripper_extra_height_m,
          "must be finite");
  ValidateNested(table, "table.");
  ValidateNested(contact, "contact.");
  ValidateNested(weld, "weld.");
  ValidateNested(fingers, "fingers.");
}

}  // namespace im3hrl::sim::arm
