#include "engine/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

namespace im3hrl::engine {
namespace {

// Known-answer vectors of Philox4x32-10 from the Random123 distribution (kat_vectors):
// counter and key all zeros, and all ones. They pin the bijection itself.
TEST(Philox4x32, MatchesRandom123KnownAnswers) {
  EXPECT_EQ(Philox4x32({0, 0, 0, 0}, {0, 0}),
            (std::array<uint32_t, 4>{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(
      Philox4x32({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu}),
      (std::array<uint32_t, 4>{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
}

// Golden values: the first draws of one named stream. They only use integer arithmetic, so they
// are the same on every compiler and machine; if they change, every recorded result file stops
// being reproducible by this build — that is what this test guards.
constexpr uint64_t kPinnedFirst = 0xa2ee595f6412224eull;
constexpr uint64_t kPinnedSecond = 0xf1e6e134cb835d86ull;

TEST(Rng, FirstValuesOfAStreamArePinned) {
  Rng rng(42, "env.reset", 7);
  const uint64_t first = rng.NextU64();
  const uint64_t second = rng.NextU64();
  EXPECT_EQ(first, kPinnedFirst);
  EXPECT_EQ(second, kPinnedSecond);
}

TEST(Rng, SameSeedNameAndIndexGiveTheSameStream) {
  Rng a(3, "replay", 11), b(3, "replay", 11);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
}

TEST(Rng, SeedNameAndIndexEachSelectADifferentStream) {
  const uint64_t base = Rng(3, "replay", 11).NextU64();
  EXPECT_NE(base, Rng(4, "replay", 11).NextU64());
  EXPECT_NE(base, Rng(3, "replay2", 11).NextU64());
  EXPECT_NE(base, Rng(3, "replay", 12).NextU64());
}

// A component added later creates its own stream; the existing streams do not move, because a
// stream's values depend only on (seed, name, index) and on its own draws.
TEST(Rng, AddingAStreamDoesNotShiftExistingOnes) {
  Rng before(9, "explore", 0);
  std::vector<uint64_t> expected;
  for (int i = 0; i < 10; ++i) expected.push_back(before.NextU64());

  Rng other(9, "new.component", 0);
  Rng after(9, "explore", 0);
  for (int i = 0; i < 10; ++i) {
    other.NextU64();
    other.Normal();
    EXPECT_EQ(after.NextU64(), expected[i]);
  }
}

TEST(Rng, UniformIsInUnitIntervalWithTheRightMoments) {
  Rng rng(1, "uniform");
  const int n = 200000;
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);  // 5 standard errors of 1/sqrt(12 n)
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
}

TEST(Rng, UniformRangeRespectsBounds) {
  Rng rng(1, "range");
  for (int i = 0; i < 10000; ++i) {
    const double v = rng.Uniform(-0.15, 0.15);
    ASSERT_GE(v, -0.15);
    ASSERT_LT(v, 0.15);
  }
}

TEST(Rng, UniformIntCoversTheRangeEvenly) {
  Rng rng(2, "int");
  const int n = 7, draws = 70000;
  std::vector<int> counts(n, 0);
  for (int i = 0; i < draws; ++i) {
    const uint64_t k = rng.UniformInt(n);
    ASSERT_LT(k, static_cast<uint64_t>(n));
    ++counts[k];
  }
  // Chi-square with 6 degrees of freedom; 22.5 is the 0.1 % critical value.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - draws / n) * (c - draws / n) / double(draws / n);
  EXPECT_LT(chi2, 22.5);
}

TEST(Rng, NormalHasZeroMeanAndUnitVariance) {
  Rng rng(5, "normal");
  const int n = 200000;
  double sum = 0, sum_sq = 0, sum_4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum_sq += x * x;
    sum_4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.012);
  EXPECT_NEAR(sum_sq / n, 1.0, 0.015);
  EXPECT_NEAR(sum_4 / n, 3.0, 0.08);  // the kurtosis of a Gaussian
}

TEST(Rng, BernoulliMatchesItsProbability) {
  Rng rng(6, "coin");
  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += rng.Bernoulli(0.1);
  EXPECT_NEAR(hits / 100000.0, 0.1, 0.005);
}

// FillNormal is a faster Normal(): the same numbers and the stream left where the scalar calls
// leave it, whatever the stream's state before (a spare normal kept, half a Philox block used)
// and whatever the count (odd counts keep a spare; long fills cross many generated batches).
TEST(Rng, FillNormalEqualsSuccessiveNormalsAndLeavesTheStreamInStep) {
  for (size_t n : {0, 1, 2, 3, 7, 64, 65, 1000, 4097}) {
    for (int prefix = 0; prefix < 4; ++prefix) {
      Rng scalar(11, "fill", n), filled(11, "fill", n);
      // prefix 1: a spare normal waiting; 2: half a block used; 3: both.
      if (prefix & 1) scalar.Normal(), filled.Normal();
      if (prefix & 2) scalar.NextU64(), filled.NextU64();
      std::vector<float> want(n), got(n + 1, -7.0f);
      for (float& x : want) x = static_cast<float>(scalar.Normal());
      filled.FillNormal(got.data(), n);
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], want[i]) << "n " << n << " i " << i;
      EXPECT_EQ(got[n], -7.0f) << "wrote past the end";
      EXPECT_EQ(filled.draws(), scalar.draws()) << "n " << n << " prefix " << prefix;
      EXPECT_EQ(filled.Normal(), scalar.Normal()) << "n " << n << " prefix " << prefix;
      EXPECT_EQ(filled.NextU64(), scalar.NextU64()) << "n " << n << " prefix " << prefix;
      EXPECT_EQ(filled.NextU64(), scalar.NextU64()) << "n " << n << " prefix " << prefix;
    }
  }
}

TEST(HashName, DistinguishesNamesAndSeeds) {
  std::set<uint64_t> hashes;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    for (const char* name : {"a", "b", "env.reset", "env.goal", ""})
      hashes.insert(HashName(seed, name));
  }
  EXPECT_EQ(hashes.size(), 50u);
}

}  // namespace
}  // namespace im3hrl::engine
