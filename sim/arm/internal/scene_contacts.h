// sim/arm/internal/scene_contacts.h — internal: which boxes of the scene touch which, and their
// forces. Boxes: the two finger pads, the palm (gripper_link's bounding box, optional), the cubes,
// the table and the floor. Pairs: pads and palm × each cube, cube × cube, pads × table,
// cubes × table and floor, each with its material (docs/physics.md). Every physics step, Apply
// evaluates all pairs with BoxBoxContact and adds the wrenches to the bodies.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "Simbody.h"
#include "sim/arm/internal/box_contact.h"
#include "sim/arm/internal/contact_state.h"
#include "sim/arm/internal/fetch_model.h"
#include "sim/arm/internal/robot_dynamics.h"

namespace im3hrl::sim::arm::internal {

class SceneContacts {
 public:
  explicit SceneContacts(const FetchModel& model);

  int num_pairs() const { return static_cast<int>(pairs_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  bool PairInvolvesCube(int pair, int cube) const;

  // State realized to Velocity. Adds contact wrenches on cubes to `body_forces` (indexed by
  // mobilized body) and the generalized forces of those on robot bodies to robot_tau[0..8].
  // Advances the friction anchors in `contacts`: call exactly once per physics step.
  void Apply(const SimTK::State& state, const JointFrames& frames,
             std::vector<ContactPairState>& contacts,
             SimTK::Vector_<SimTK::SpatialVec>& body_forces, double* robot_tau);

 private:
  struct Box {
    int robot_body = -1;  // 0..8, or −1
    int cube = -1;        // cube index, or −1; both −1: the table (Ground)
    SimTK::Vec3 center_in_body{0};
    SimTK::Vec3 half_extent{0};
    std::array<int, 3> lattice{3, 3, 3};
  };
  struct Pair {
    int a, b;
    const ContactMaterial* material;
  };
  int AddBox(const Box& box);

  const FetchModel& model_;
  ContactTuning tuning_;
  std::vector<Box> boxes_;
  std::vector<Pair> pairs_;
  std::vector<std::string> names_;
  std::vector<BoxFrame> frames_;  // scratch, one per box
};

}  // namespace im3hrl::sim::arm::internal
