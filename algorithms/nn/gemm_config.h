// algorithms/nn/gemm_config.h — which GEMM kernel a network's products run on, and at what
// input precision. Spec keys (a table `nn` in every network's config, e.g. `ddpg.nn.backend`):
//   backend   "eigen"  (default: Eigen's kernel; portable, bit-identical across CPU vendors at one
//                       ISA level, the reference that the seeded goldens pin)
//             "onednn" (oneDNN matmul at the best kernel the CPU has; needs a build with oneDNN)
//   precision "fp32"   (default)
//             "bf16"   (onednn only: GEMM inputs rounded to bfloat16, fp32 accumulation and output;
//                       weights, gradients, Adam and element-wise operations stay fp32)
#pragma once

#include <string>

#include "engine/core/visit.h"

namespace im3hrl::algorithms::nn {

enum class GemmBackend { kEigen, kOneDnn };
enum class Precision { kFp32, kBf16 };

struct GemmConfig {
  GemmBackend backend = GemmBackend::kEigen;
  Precision precision = Precision::kFp32;
};

inline constexpr engine::Choice<GemmBackend> kGemmBackendNames[] = {
    {"eigen", GemmBackend::kEigen}, {"onednn", GemmBackend::kOneDnn}};
inline constexpr engine::Choice<Precision> kPrecisionNames[] = {{"fp32", Precision::kFp32},
                                                                {"bf16", Precision::kBf16}};

// The spec form of GemmConfig: the spec reader reads the names straight into the enums (an
// unknown name is refused there, naming the options).
struct NnSpec {
  GemmBackend backend = GemmBackend::kEigen;
  Precision precision = Precision::kFp32;

  template <typename V>
  void Visit(V& v) {
    v("backend", backend, kGemmBackendNames);
    v("precision", precision, kPrecisionNames);
  }
  // Throws ConfigError for bf16 on the eigen backend, or onednn in a build without it.
  void Validate() const;
  GemmConfig Resolve() const { return {backend, precision}; }
};

const char* BackendName(GemmBackend backend);
const char* PrecisionName(Precision precision);

// Whether this build has the oneDNN backend.
bool OneDnnAvailable();

// The columns of onednn products are run in pieces of this many, then a remainder in powers of
// two (onednn_gemm.cc): each piece size is a primitive of its own.
constexpr int kOneDnnColumnPiece = 256;
// A product's columns may be computed in separate calls that each start at a multiple of this
// (the last ending where the whole would), every column's bits unchanged: on eigen, whole
// 16-column groups keep each column's place in the vector loops and the kernel's column panels;
// on onednn, whole pieces keep the primitive that computes each column.
int IndependentColumnBlock(GemmBackend backend);
// oneDNN's run-time version, the ISA it dispatches to and the kernels it picks for a typical
// network product in fp32 and bf16, e.g. "onednn 2.6.3, isa avx512_core_bf16, fp32 brg:avx512_core,
// bf16 brg:avx512_core_bf16"; "onednn: not built" without it.
std::string OneDnnDescription();

}  // namespace im3hrl::algorithms::nn
