#include "engine/core/rng.h"

#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::engine {
namespace {

constexpr uint32_t kPhiloxM0 = 0xD2511F53u;
constexpr uint32_t kPhiloxM1 = 0xCD9E8D57u;
constexpr uint32_t kPhiloxW0 = 0x9E3779B9u;
constexpr uint32_t kPhiloxW1 = 0xBB67AE85u;

uint64_t SplitMix64Finalize(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Philox4x32-10 of kBulkBlocks consecutive counters (lower half from `first`, upper `index`),
// as the two 64-bit draws NextU64 makes of each: lanes side by side, so the compiler can run the
// rounds of many blocks in one vector instruction. Same arithmetic as Philox4x32.
constexpr int kBulkBlocks = 32;
void PhiloxBulk(uint64_t first, uint64_t index, std::array<uint32_t, 2> key, uint64_t* out) {
  uint32_t c0[kBulkBlocks], c1[kBulkBlocks], c2[kBulkBlocks], c3[kBulkBlocks];
  for (int b = 0; b < kBulkBlocks; ++b) {
    const uint64_t counter = first + static_cast<uint64_t>(b);
    c0[b] = static_cast<uint32_t>(counter);
    c1[b] = static_cast<uint32_t>(counter >> 32);
    c2[b] = static_cast<uint32_t>(index);
    c3[b] = static_cast<uint32_t>(index >> 32);
  }
  uint32_t k0 = key[0], k1 = key[1];
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += kPhiloxW0;
      k1 += kPhiloxW1;
    }
    for (int b = 0; b < kBulkBlocks; ++b) {
      const uint64_t p0 = uint64_t{kPhiloxM0} * c0[b];
      const uint64_t p1 = uint64_t{kPhiloxM1} * c2[b];
      const uint32_t n0 = static_cast<uint32_t>(p1 >> 32) ^ c1[b] ^ k0;
      const uint32_t n2 = static_cast<uint32_t>(p0 >> 32) ^ c3[b] ^ k1;
      c1[b] = static_cast<uint32_t>(p1);
      c3[b] = static_cast<uint32_t>(p0);
      c0[b] = n0;
      c2[b] = n2;
    }
  }
  for (int b = 0; b < kBulkBlocks; ++b) {
    out[2 * b] = uint64_t{c0[b]} | (uint64_t{c1[b]} << 32);
    out[2 * b + 1] = uint64_t{c2[b]} | (uint64_t{c3[b]} << 32);
  }
}

}  // namespace

std::array<uint32_t, 4> Philox4x32(std::array<uint32_t, 4> ctr, std::array<uint32_t, 2> key) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      key[0] += kPhiloxW0;
      key[1] += kPhiloxW1;
    }
    const uint64_t p0 = uint64_t{kPhiloxM0} * ctr[0];
    const uint64_t p1 = uint64_t{kPhiloxM1} * ctr[2];
    ctr = {static_cast<uint32_t>(p1 >> 32) ^ ctr[1] ^ key[0], static_cast<uint32_t>(p1),
           static_cast<uint32_t>(p0 >> 32) ^ ctr[3] ^ key[1], static_cast<uint32_t>(p0)};
  }
  return ctr;
}

uint64_t HashName(uint64_t seed, std::string_view name) {
  uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a offset basis
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001B3ull;  // FNV-1a prime
  }
  return SplitMix64Finalize(SplitMix64Finalize(seed + 0x9E3779B97F4A7C15ull) ^ h);
}

Rng::Rng(uint64_t seed, std::string_view name, uint64_t index) : index_(index) {
  const uint64_t k = HashName(seed, name);
  key_ = {static_cast<uint32_t>(k), static_cast<uint32_t>(k >> 32)};
}

uint64_t Rng::NextU64() {
  if (block_pos_ == 2) {
    const auto out =
        Philox4x32({static_cast<uint32_t>(counter_), static_cast<uint32_t>(counter_ >> 32),
                    static_cast<uint32_t>(index_), static_cast<uint32_t>(index_ >> 32)},
                   key_);
    ++counter_;
    block_ = {uint64_t{out[0]} | (uint64_t{out[1]} << 32),
              uint64_t{out[2]} | (uint64_t{out[3]} << 32)};
    block_pos_ = 0;
  }
  return block_[block_pos_++];
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

uint64_t Rng::UniformInt(uint64_t n) {
  IM3HRL_DEMAND(n > 0, "UniformInt needs a non-empty range");
  // Lemire's nearly divisionless method, 64-bit: reject the low products that would bias.
  unsigned __int128 m = static_cast<unsigned __int128>(NextU64()) * n;
  uint64_t low = static_cast<uint64_t>(m);
  if (low < n) {
    const uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(NextU64()) * n;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

double Rng::Normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(s) / s);
  spare_normal_ = v * scale;
  has_spare_normal_ = true;
  return u * scale;
}

void Rng::FillNormal(float* out, size_t n) {
  size_t i = 0;
  if (n > 0 && has_spare_normal_) {
    has_spare_normal_ = false;
    out[i++] = static_cast<float>(spare_normal_);
  }
  if (i == n) return;
  // The draws, buffered: buffer[pos] is the stream's draw number `next`; blocks are generated
  // ahead and the stream is set back to the first draw not consumed at the end (counter-based,
  // so any position is a counter and an offset).
  uint64_t buffer[2 * kBulkBlocks];
  int pos = 0, filled = 0;
  uint64_t next_block = counter_;  // the block after those already in the buffer
  for (int p = block_pos_; p < 2; ++p) buffer[filled++] = block_[p];  // the current block's rest
  auto draw = [&]() {
    if (pos == filled) {
      PhiloxBulk(next_block, index_, key_, buffer);
      next_block += kBulkBlocks;
      pos = 0;
      filled = 2 * kBulkBlocks;
    }
    return static_cast<double>(buffer[pos++] >> 11) * 0x1.0p-53;  // as Uniform()
  };
  while (i < n) {
    double u, v, s;
    do {
      u = 2.0 * draw() - 1.0;
      v = 2.0 * draw() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    out[i++] = static_cast<float>(u * scale);
    if (i < n) {
      out[i++] = static_cast<float>(v * scale);
    } else {
      spare_normal_ = v * scale;
      has_spare_normal_ = true;
    }
  }
  // Where NextU64 would stand: the buffer's draw `pos` is block (next_block − unread blocks).
  const int unread = filled - pos;  // draws generated but not consumed
  if (unread % 2 == 0) {
    counter_ = next_block - static_cast<uint64_t>(unread / 2);
    block_pos_ = 2;
  } else {
    // The last consumed draw was the first half of a block: keep that block, second half next.
    counter_ = next_block - static_cast<uint64_t>(unread / 2);
    block_ = {buffer[pos - 1], buffer[pos]};
    block_pos_ = 1;
  }
}

}  // namespace im3hrl::engine
