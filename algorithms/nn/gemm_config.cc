#include "algorithms/nn/gemm_config.h"

#include <string>
#include <vector>

#include "algorithms/nn/onednn_gemm.h"
#include "engine/core/check.h"

#if IM3HRL_HAVE_ONEDNN
#include "oneapi/dnnl/dnnl.hpp"
#endif

namespace im3hrl::algorithms::nn {
void NnSpec::Validate() const {
  if (backend == GemmBackend::kOneDnn && !OneDnnAvailable()) {
    throw engine::ConfigError("backend", engine::FormatValue(BackendName(backend)),
                              "this build has no oneDNN (install libdnnl-dev and rebuild)");
  }
  if (precision == Precision::kBf16 && backend != GemmBackend::kOneDnn) {
    throw engine::ConfigError("precision", engine::FormatValue(PrecisionName(precision)),
                              "bf16 needs backend = \"onednn\"");
  }
}

const char* BackendName(GemmBackend backend) {
  return backend == GemmBackend::kOneDnn ? "onednn" : "eigen";
}

const char* PrecisionName(Precision precision) {
  return precision == Precision::kBf16 ? "bf16" : "fp32";
}

bool OneDnnAvailable() { return IM3HRL_HAVE_ONEDNN != 0; }

int IndependentColumnBlock(GemmBackend backend) {
  return backend == GemmBackend::kOneDnn ? kOneDnnColumnPiece : 16;
}

std::string OneDnnDescription() {
#if IM3HRL_HAVE_ONEDNN
  const dnnl_version_t* v = dnnl_version();
  std::string text = "onednn " + std::to_string(v->major) + "." + std::to_string(v->minor) + "." +
                     std::to_string(v->patch) + ", isa ";
  switch (dnnl::get_effective_cpu_isa()) {
    case dnnl::cpu_isa::avx2:
      text += "avx2";
      break;
    case dnnl::cpu_isa::avx2_vnni:
      text += "avx2_vnni";
      break;
    case dnnl::cpu_isa::avx512_core:
      text += "avx512_core";
      break;
    case dnnl::cpu_isa::avx512_core_vnni:
      text += "avx512_core_vnni";
      break;
    case dnnl::cpu_isa::avx512_core_bf16:
      text += "avx512_core_bf16";
      break;
    case dnnl::cpu_isa::avx512_core_amx:
      text += "avx512_core_amx";
      break;
    default:
      text += "other";
      break;
  }
  // The kernels of the actor-critic's hidden-layer product at batch 256.
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    OneDnnGemm gemm(precision);
    std::vector<float> a(256 * 256, 0.0f), b(256 * 256, 0.0f), c(256 * 256, 0.0f);
    gemm.AddProduct(256, 256, 256, a.data(), 256, false, b.data(), 256, false, c.data(), 256);
    text += std::string(", ") + PrecisionName(precision) + " " + gemm.last_kernel();
  }
  return text;
#else
  return "onednn: not built";
#endif
}

}  // namespace im3hrl::algorithms::nn
