// engine/core/rng.h — named, counter-based random streams.
// A stream is identified by (seed, name, index): the seed and name hash to a Philox4x32-10 key,
// the index fills the upper half of the counter, and draws advance the lower half. Streams are
// independent of creation order, so adding a component never shifts another one's numbers, and a
// value depends only on what is drawn from its own stream, never on threads. All transforms
// (uniform, bounded integer, normal) are our own, so outputs do not depend on the C++ library.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace im3hrl::engine {

// The raw Philox4x32-10 bijection (Salmon et al., SC'11), exposed for known-answer tests.
std::array<uint32_t, 4> Philox4x32(std::array<uint32_t, 4> counter, std::array<uint32_t, 2> key);

// 64-bit FNV-1a of a name, then a SplitMix64 finaliser: a stable hash for stream keys.
uint64_t HashName(uint64_t seed, std::string_view name);

class Rng {
 public:
  Rng(uint64_t seed, std::string_view name, uint64_t index = 0);

  uint64_t NextU64();
  double Uniform();                      // [0, 1), 53 random bits
  double Uniform(double lo, double hi);  // [lo, hi)
  uint64_t UniformInt(uint64_t n);       // [0, n), unbiased (Lemire); n > 0
  bool Bernoulli(double p) { return Uniform() < p; }
  double Normal();  // standard normal (Marsaglia polar method)
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }
  // out[i] = static_cast<float>(Normal()) for i < n, in order, leaving the stream exactly where
  // those n calls would: the same numbers, with the Philox blocks computed many at a time.
  void FillNormal(float* out, size_t n);

  uint64_t draws() const { return counter_; }  // Philox blocks consumed so far

 private:
  std::array<uint32_t, 2> key_;
  uint64_t index_;
  uint64_t counter_ = 0;
  std::array<uint64_t, 2> block_{};
  int block_pos_ = 2;  // 2 = block exhausted
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace im3hrl::engine
