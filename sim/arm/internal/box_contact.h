// sim/arm/internal/box_contact.h — penalty contact between two boxes with true static friction.
// Simbody 3.7 has no box–box contact (docs/physics.md), so every contact in the scene goes
// through BoxBoxContact: a SAT test over the 6 face axes picks the contact face (with
// hysteresis), then the surface points of a lattice on each sampling box (3×3×3 for a cube,
// 5×3×3 along a finger pad's 7.7 cm length) are pushed out of the other box's contact face
// by a spring-damper, and held tangentially by a stick anchor per point (elasto-plastic
// Coulomb friction: no creep while sticking).
// The persistent part (SAT axis, anchors) lives in ContactPairState, which is plain data and
// part of ArmState, so that saving a state and stepping it again replays bit for bit.
#pragma once

#include "SimTKcommon.h"
#include "sim/arm/fetch_arm_config.h"
#include "sim/arm/internal/contact_state.h"

namespace im3hrl::sim::arm::internal {

// A box at one instant, everything in ground: centre, axes (columns of rotation), half
// extents, and the velocity of its centre.
struct BoxFrame {
  SimTK::Vec3 center;
  SimTK::Mat33 rotation;
  SimTK::Vec3 half_extent;
  SimTK::Vec3 angular_velocity;
  SimTK::Vec3 velocity;
  double bounding_radius = 0;
  bool samples = true;  // false for the table: it is one-sided and has no sample points
  std::array<int, 3> lattice{3, 3, 3};  // sample points per axis (odd, ≥ 3; ≤ 42 on the surface)
};

// Net effect of one pair, in ground: the force on A (B gets the opposite) and the torques on
// each box about its own centre.
struct PairWrench {
  SimTK::Vec3 force_on_a{0};
  SimTK::Vec3 torque_on_a{0};
  SimTK::Vec3 torque_on_b{0};
  int active_points = 0;
};

struct ContactTuning {
  double edge_ramp_m;
  double axis_hysteresis_m;
  double axis_hysteresis_ratio;
};

// Computes the pair's wrench and advances its anchors; call exactly once per physics step.
void BoxBoxContact(const BoxFrame& a, const BoxFrame& b, const ContactMaterial& material,
                   const ContactTuning& tuning, ContactPairState& state, PairWrench& out);

}  // namespace im3hrl::sim::arm::internal
