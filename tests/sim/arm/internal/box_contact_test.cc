// BoxBoxContact in isolation: a 5 cm, 2 kg cube on the table box with the table material
// (k 2e5 N/m per face, k_t 2e4 N/m, μ 1), no motion, so every force is a spring force.
#include "sim/arm/internal/box_contact.h"

#include <gtest/gtest.h>

namespace im3hrl::sim::arm::internal {
namespace {

using SimTK::Vec3;

BoxFrame Box(const Vec3& center, const Vec3& half, bool samples = true) {
  BoxFrame b;
  b.center = center;
  b.rotation = SimTK::Mat33(1, 0, 0, 0, 1, 0, 0, 0, 1);
  b.half_extent = half;
  b.angular_velocity = Vec3(0);
  b.velocity = Vec3(0);
  b.bounding_radius = half.norm();
  b.samples = samples;
  return b;
}

const ContactMaterial kTable = {2e5, 150, 1.0, 2e4, 150};
const ContactTuning kTuning = {0.001, 0.0002, 1.2};
const BoxFrame kTableBox = Box(Vec3(1.65, 0.75, 0.2), Vec3(0.6, 0.45, 0.2), false);

TEST(BoxContactTest, RestingCubeCarriesItsWeightWithItsBottomFace) {
  const double depth = 1e-4;
  const BoxFrame cube = Box(Vec3(1.3, 0.7, 0.4 + 0.025 - depth), Vec3(0.025));
  ContactPairState state;
  PairWrench w;
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  EXPECT_EQ(w.active_points, 9);
  EXPECT_NEAR(w.force_on_a[2], kTable.stiffness_n_per_m * depth, 1e-9);  // 20 N up
  EXPECT_NEAR(w.force_on_a[0], 0, 1e-12);
  EXPECT_NEAR(w.torque_on_a.norm(), 0, 1e-9);
  EXPECT_TRUE(state.axis == 2 || state.axis == 5) << int(state.axis);  // a vertical axis
}

TEST(BoxContactTest, SeparatedBoxesExertNothingAndForgetTheirHistory) {
  BoxFrame cube = Box(Vec3(1.3, 0.7, 0.4249), Vec3(0.025));
  ContactPairState state;
  PairWrench w;
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  ASSERT_GT(w.active_points, 0);
  cube.center[2] = 0.43;  // 5 mm above the table
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  EXPECT_EQ(w.active_points, 0);
  EXPECT_EQ(w.force_on_a.norm(), 0);
  EXPECT_EQ(state, ContactPairState{});
}

TEST(BoxContactTest, StickAnchorHoldsWithoutCreepThenSlipsAtTheFrictionLimit) {
  const double depth = 1e-4;  // 20 N normal: the friction limit is 20 N
  BoxFrame cube = Box(Vec3(1.3, 0.7, 0.4 + 0.025 - depth), Vec3(0.025));
  ContactPairState state;
  PairWrench w;
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);  // anchors set here
  cube.center[0] += 2e-4;                                     // 0.2 mm: 4 N < 20 N
  for (int k = 0; k < 100; ++k) {
    BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
    // A spring back to the anchors, the same every call: no creep.
    ASSERT_NEAR(w.force_on_a[0], -kTable.tangential_stiffness_n_per_m * 2e-4, 1e-9);
  }
  cube.center[0] += 5e-3;  // far past the limit: the anchors are dragged along
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  EXPECT_NEAR(w.force_on_a[0], -kTable.friction * w.force_on_a[2], 1e-9);
  // The dragged anchors trail by exactly μ·fn / k_t = 1 mm; 1.2 mm back reverses the force.
  cube.center[0] -= 1.2e-3;
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  EXPECT_NEAR(w.force_on_a[0], kTable.tangential_stiffness_n_per_m * 2e-4, 1e-6);
}

TEST(BoxContactTest, FlushStackedCubesPushWithBothFacesAndRampedEdges) {
  // Two equal flush faces: 9 points from each box; their edge points lie on the other face's
  // boundary, where the edge ramp weighs them 1/2 (corners 1/4): 4 of 9 per face.
  const ContactMaterial cubes = {1e5, 200, 1.0, 1e4, 150};
  const double depth = 1e-4;
  const BoxFrame bottom = Box(Vec3(1.3, 0.7, 0.425), Vec3(0.025));
  const BoxFrame top = Box(Vec3(1.3, 0.7, 0.475 - depth), Vec3(0.025));
  ContactPairState state;
  PairWrench w;
  BoxBoxContact(top, bottom, cubes, kTuning, state, w);
  EXPECT_EQ(w.active_points, 18);
  EXPECT_NEAR(w.force_on_a[2], 2 * (4.0 / 9.0) * cubes.stiffness_n_per_m * depth, 1e-6);
}

TEST(BoxContactTest, CubeBeyondTheTableEdgeIsNotSupported) {
  const BoxFrame cube = Box(Vec3(2.25 + 0.026, 0.7, 0.4249), Vec3(0.025));
  ContactPairState state;
  PairWrench w;
  BoxBoxContact(cube, kTableBox, kTable, kTuning, state, w);
  EXPECT_EQ(w.force_on_a[2], 0);
}

}  // namespace
}  // namespace im3hrl::sim::arm::internal
