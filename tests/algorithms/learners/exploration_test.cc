#include "algorithms/learners/exploration.h"

#include <gtest/gtest.h>

#include <cmath>

namespace im3hrl::algorithms::learners {
namespace {

TEST(Exploration, WithoutNoiseTheActionIsOnlyClippedToMaxU) {
  engine::Rng rng(1, "test");
  float action[3] = {0.25f, -2.0f, 3.0f};
  AddExplorationNoise(0.0, 0.0, 1.0, rng, action, 3);
  EXPECT_EQ(action[0], 0.25f);
  EXPECT_EQ(action[1], -1.0f);
  EXPECT_EQ(action[2], 1.0f);
}

TEST(Exploration, ARandomActionIgnoresThePolicyAndStaysWithinMaxU) {
  for (int i = 0; i < 50; ++i) {
    engine::Rng a(2, "test", i), b(2, "test", i);
    float from_zero[2] = {0.0f, 0.0f}, from_one[2] = {1.0f, -1.0f};
    AddExplorationNoise(0.1, 1.0, 0.5, a, from_zero, 2);
    AddExplorationNoise(0.1, 1.0, 0.5, b, from_one, 2);
    for (int d = 0; d < 2; ++d) {
      EXPECT_EQ(from_zero[d], from_one[d]);
      EXPECT_GE(from_zero[d], -0.5f);
      EXPECT_LE(from_zero[d], 0.5f);
    }
  }
}

// The uniform draws are made whether or not they replace the action, so what follows in the
// stream does not depend on random_eps' outcome.
TEST(Exploration, TheStreamAdvancesTheSameWhetherOrNotTheActionIsRandom) {
  engine::Rng never(3, "test"), always(3, "test");
  float a[4] = {0, 0, 0, 0}, b[4] = {0, 0, 0, 0};
  AddExplorationNoise(0.2, 0.0, 1.0, never, a, 4);
  AddExplorationNoise(0.2, 1.0, 1.0, always, b, 4);
  EXPECT_NE(a[0], b[0]);
  EXPECT_EQ(never.Uniform(), always.Uniform());
}

TEST(Exploration, GaussianNoiseHasStandardDeviationNoiseEpsTimesMaxU) {
  engine::Rng rng(4, "test");
  const int n = 20000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    float action[1] = {0.0f};
    AddExplorationNoise(0.1, 0.0, 2.0, rng, action, 1);  // σ = 0.2, clipping at 10σ
    sum += action[0];
    sum_sq += double(action[0]) * action[0];
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.006);  // 4 standard errors
  EXPECT_NEAR(std::sqrt(sum_sq / n - mean * mean), 0.2, 0.004);
}

}  // namespace
}  // namespace im3hrl::algorithms::learners
