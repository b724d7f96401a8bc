// sim/arm/fetch_arm_config.h — every tunable number of the Simbody Fetch arm, with the reference
// values as defaults (docs/physics.md, for the robot and the Simbody emulation,
// docs/modular-fetch-arm.md for the table). docs/physics.md says why the contact and control
// numbers are stable at the 2 ms step.
#pragma once

#include <vector>

namespace im3hrl::sim::arm {

// A static box; the top face is the support. A cube pushed past an edge falls off.
struct TableConfig {
  std::vector<double> center_m = {1.65, 0.75, 0.2};  // modular env (multi_task_fetch_arm.xml)
  std::vector<double> half_extent_m = {0.6, 0.45, 0.2};

  static TableConfig PickAndPlace() { return {{1.3, 0.75, 0.2}, {0.25, 0.35, 0.2}}; }
  double top_z_m() const { return center_m[2] + half_extent_m[2]; }

  template <typename V>
  void Visit(V& v) {
    v("center_m", center_m);
    v("half_extent_m", half_extent_m);
  }
  void Validate() const;
};

// Penalty contact between two boxes: `stiffness_n_per_m` is for one face (its 9 sample points
// share it), friction is elasto-plastic with a stick anchor per sample point.
struct ContactMaterial {
  double stiffness_n_per_m = 2e5;
  double damping_ns_per_m = 150;
  double friction = 1.0;  // static = dynamic: the anchor model has true sticking
  double tangential_stiffness_n_per_m = 2e4;
  double tangential_damping_ns_per_m = 150;

  template <typename V>
  void Visit(V& v) {
    v("stiffness_n_per_m", stiffness_n_per_m);
    v("damping_ns_per_m", damping_ns_per_m);
    v("friction", friction);
    v("tangential_stiffness_n_per_m", tangential_stiffness_n_per_m);
    v("tangential_damping_ns_per_m", tangential_damping_ns_per_m);
  }
  void Validate() const;
};

struct ContactConfig {
  ContactMaterial pad_cube = {2e5, 100, 1.0, 5e4, 200};   // finger pads and palm against cubes
  ContactMaterial cube_cube = {1e5, 200, 1.0, 1e4, 150};  // a stack: two 2 kg bodies
  ContactMaterial table = {2e5, 150, 1.0, 2e4, 150};      // cubes and pads against the table
  double edge_ramp_m = 0.001;         // force weight ramps 0 → 1 across ±half this at face edges
  double axis_hysteresis_m = 0.0002;  // a new SAT axis must beat the current one by this ...
  double axis_hysteresis_ratio = 1.2;  // ... and by this factor

  template <typename V>
  void Visit(V& v) {
    v("pad_cube", pad_cube);
    v("cube_cube", cube_cube);
    v("table", table);
    v("edge_ramp_m", edge_ramp_m);
    v("axis_hysteresis_m", axis_hysteresis_m);
    v("axis_hysteresis_ratio", axis_hysteresis_ratio);
  }
  void Validate() const;
};

// MuJoCo's soft weld between the mocap body and gripper_link (solref, solimp; docs/physics.md),
// emulated as one 6-row soft equality solved with the arm's operational-space inertia.
struct WeldConfig {
  double time_constant_s = 0.02;  // solref[0]
  double damping_ratio = 1.0;     // solref[1]
  double impedance_min = 0.9;     // solimp: dmin, dmax, width, midpoint, power
  double impedance_max = 0.95;
  double impedance_width_m = 0.001;
  double impedance_midpoint = 0.5;
  double impedance_power = 2.0;

  template <typename V>
  void Visit(V& v) {
    v("time_constant_s", time_constant_s);
    v("damping_ratio", damping_ratio);
    v("impedance_min", impedance_min);
    v("impedance_max", impedance_max);
    v("impedance_width_m", impedance_width_m);
    v("impedance_midpoint", impedance_midpoint);
    v("impedance_power", impedance_power);
  }
  void Validate() const;
};

struct FingerConfig {
  double servo_stiffness_n_per_m = 4000;  // MuJoCo's 30000 squeezes 700 N; 4000 gives ≈ 95 N
  double servo_damping_ns_per_m = 200;
  double command_max_m = 0.06;           // ctrl = clamp(q + a3, 0, this)
  double mimic_stiffness_n_per_m = 2e4;  // soft coupling on (q_r − q_l): stands in for the
  double mimic_damping_ns_per_m = 200;   // armature 100 that resists asymmetric motion
  double limit_stiffness_n_per_m = 2e5;  // penalty stops at [0, 0.05]
  double limit_damping_ns_per_m = 500;

  template <typename V>
  void Visit(V& v) {
    v("servo_stiffness_n_per_m", servo_stiffness_n_per_m);
    v("servo_damping_ns_per_m", servo_damping_ns_per_m);
    v("command_max_m", command_max_m);
    v("mimic_stiffness_n_per_m", mimic_stiffness_n_per_m);
    v("mimic_damping_ns_per_m", mimic_damping_ns_per_m);
    v("limit_stiffness_n_per_m", limit_stiffness_n_per_m);
    v("limit_damping_ns_per_m", limit_damping_ns_per_m);
  }
  void Validate() const;
};

struct FetchArmConfig {
  int num_cubes = 2;
  double cube_half_size_m = 0.025;
  double cube_mass_kg = 2.0;
  double physics_step_s = 0.002;  // 20 physics steps per 0.04 s env step
  int substeps = 20;
  double action_scale_m = 0.05;                   // gripper target displacement at |a| = 1
  double joint_limit_stiffness_nm_per_rad = 1e5;  // arm penalty stops, outside the controller
  double joint_limit_damping_nms_per_rad = 300;
  int setup_env_steps = 10;  // _env_setup: 10 × 20 substeps toward the fixed setup target
  double gripper_extra_height_m = 0.2;
  bool palm_contact = true;  // the gripper_link body also touches cubes (its mesh bounding box)
  bool floor = true;         // cubes falling off the table land on the floor at z = 0
  TableConfig table;
  ContactConfig contact;
  WeldConfig weld;
  FingerConfig fingers;

  // Inner pad face to the gripper axis with a finger joint at 0: the pads' geometry, fixed by
  // the model (not a spec key).
  static constexpr double kPadGap_m = 0.0009;

  double env_step_s() const { return physics_step_s * substeps; }
  double cube_size_m() const { return 2 * cube_half_size_m; }  // edge length
  // The gap between the pads with the finger joints at `right_m` and `left_m`.
  static double FingerOpening(double right_m, double left_m) {
    return 2 * kPadGap_m + right_m + left_m;
  }

  template <typename V>
  void Visit(V& v) {
    v("num_cubes", num_cubes);
    v("cube_half_size_m", cube_half_size_m);
    v("cube_mass_kg", cube_mass_kg);
    v("physics_step_s", physics_step_s);
    v("substeps", substeps);
    v("action_scale_m", action_scale_m);
    v("joint_limit_stiffness_nm_per_rad", joint_limit_stiffness_nm_per_rad);
    v("joint_limit_damping_nms_per_rad", joint_limit_damping_nms_per_rad);
    v("setup_env_steps", setup_env_steps);
    v("gripper_extra_height_m", gripper_extra_height_m);
    v("palm_contact", palm_contact);
    v("floor", floor);
    v("table", table);
    v("contact", contact);
    v("weld", weld);
    v("fingers", fingers);
  }
  void Validate() const;
};

}  // namespace im3hrl::sim::arm
