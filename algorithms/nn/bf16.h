// algorithms/nn/bf16.h — float32 → bfloat16 rounding (round to nearest, ties to even), the
// conversion the bf16 GEMM applies to its inputs. A NaN stays a (quiet) NaN; values beyond the
// largest bf16 round to ±infinity as IEEE rounding does. Inline so that the block conversion
// vectorises.
#pragma once

#include <cstdint>
#include <cstring>

namespace im3hrl::algorithms::nn {

inline uint16_t ToBf16(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const uint32_t rounded = (bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16;
  const bool is_nan = (bits & 0x7FFFFFFFu) > 0x7F800000u;
  return static_cast<uint16_t>(is_nan ? ((bits >> 16) | 0x0040u) : rounded);
}

inline float FromBf16(uint16_t x) {
  const uint32_t bits = uint32_t{x} << 16;
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

// A column-major rows × cols block with leading dimension `ld` → a compact (ld = rows) bf16 block.
inline void BlockToBf16(const float* source, long rows, long cols, long ld, uint16_t* target) {
  for (long j = 0; j < cols; ++j) {
    const float* column = source + j * ld;
    uint16_t* out = target + j * rows;
    for (long i = 0; i < rows; ++i) out[i] = ToBf16(column[i]);
  }
}

}  // namespace im3hrl::algorithms::nn
