#include "sim/task/placements.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::sim::task {
namespace {

TEST(PlacementsTest, FollowTheModularEnvResetDistribution) {
  const arm::Vec3d g0 = {1.3419, 0.7491, 0.5347};
  for (int e = 0; e < 200; ++e) {
    engine::Rng rng(3, "test.placements", e);
    const auto p = SampleCubePlacements(g0, 3, 0.15, 0.1, rng);
    ASSERT_EQ(p.size(), 3u);
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_LE(std::abs(p[i].x_m - g0[0]), 0.15);
      EXPECT_LE(std::abs(p[i].y_m - g0[1]), 0.15);
      EXPECT_GE(std::hypot(p[i].x_m - g0[0], p[i].y_m - g0[1]), 0.1);
      for (size_t j = 0; j < i; ++j) {
        EXPECT_GE(std::hypot(p[i].x_m - p[j].x_m, p[i].y_m - p[j].y_m), 0.1);
      }
    }
  }
}

TEST(PlacementsTest, SameStreamSamePlacements) {
  const arm::Vec3d g0 = {1.3419, 0.7491, 0.5347};
  engine::Rng a(5, "x", 2), b(5, "x", 2);
  const auto pa = SampleCubePlacements(g0, 2, 0.15, 0.1, a);
  const auto pb = SampleCubePlacements(g0, 2, 0.15, 0.1, b);
  EXPECT_EQ(pa[1].x_m, pb[1].x_m);
  EXPECT_EQ(pa[1].y_m, pb[1].y_m);
}

// Three cubes 0.1 m apart do not fit within ±0.05 m of g0 while keeping 0.1 m from it: the
// sampler gives up with a message instead of drawing forever (or aborting).
TEST(PlacementsTest, AnImpossibleRuleIsAnInputError) {
  const arm::Vec3d g0 = {1.3419, 0.7491, 0.5347};
  engine::Rng rng(1, "x");
  try {
    SampleCubePlacements(g0, 3, 0.05, 0.1, rng);
    FAIL() << "placed";
  } catch (const engine::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot place 3 cubes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace im3hrl::sim::task
