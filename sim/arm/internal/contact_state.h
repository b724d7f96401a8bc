// sim/arm/internal/contact_state.h — the persistent part of one box–box contact pair (plain data).
// It is part of ArmState: the SAT axis with hysteresis and one stick anchor per sample point
// are history, so a state without them would not replay bit for bit.
#pragma once

#include <array>
#include <cstdint>

namespace im3hrl::sim::arm::internal {

// Surface points of the sample lattice of the finest box (a pad: 5×3×3); a cube has 26.
inline constexpr int kLatticePoints = 42;

// Slots [0, 42): points of box A on B's face; [42, 84): points of B on A's face.
struct ContactPairState {
  int8_t axis = -1;  // SAT axis carrying the contact: 0..2 A's axes, 3..5 B's; −1 none
  std::array<int8_t, 2> face{-1, -1};  // per side: the other box's contact face (2·axis + sign)
  std::array<uint8_t, 2 * kLatticePoints> stuck{};  // 1 while the point has an anchor
  std::array<std::array<double, 3>, 2 * kLatticePoints> anchor_m{};  // in the other box's frame

  void Clear() {
    axis = -1;
    face = {-1, -1};
    stuck.fill(0);
    for (auto& a : anchor_m) a = {0, 0, 0};
  }
  bool operator==(const ContactPairState& other) const {
    return axis == other.axis && face == other.face && stuck == other.stuck &&
           anchor_m == other.anchor_m;
  }
};

}  // namespace im3hrl::sim::arm::internal
