// algorithms/nn/onednn_gemm.h — c += op(a)·op(b) on oneDNN's matmul (GemmWorkspace's "onednn"
// backend). Column-major operands are handed to oneDNN as the row-major transposed problem
// cᵀ = op(b)ᵀ·op(a)ᵀ, the layouts its brgemm kernels take directly. The columns of c, and a long
// reduction, run in pieces of 256 plus a power-of-two remainder, so that varying batch sizes
// reuse a bounded set of primitives; one primitive per piece shape (sizes, transposes, strides),
// created on first use and kept; a user scratchpad that grows to the largest primitive's. Every
// primitive is created and run with one OpenMP thread (the caller's setting is restored), so the
// bits never depend on the thread count. In bf16 the operands are first rounded into compact bf16
// buffers owned here, except an `a` operand frozen beforehand (FreezeOperand: the weights of a
// network that only runs forward for a while, e.g. during model rollouts), whose rounding is kept
// and reused: the same bits without re-rounding every weight for every product. Built only with
// oneDNN; otherwise constructing one throws.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "algorithms/nn/gemm_config.h"

namespace im3hrl::algorithms::nn {

class OneDnnGemm {
 public:
  explicit OneDnnGemm(Precision precision);
  ~OneDnnGemm();
  OneDnnGemm(const OneDnnGemm&) = delete;
  OneDnnGemm& operator=(const OneDnnGemm&) = delete;

  // c (m × n, leading dimension ldc) += op(a)·op(b); a is stored m × k (k × m if transposed)
  // with leading dimension lda, b likewise k × n (n × k). m, n, k ≥ 1.
  void AddProduct(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda,
                  bool transpose_a, const float* b, Eigen::Index ldb, bool transpose_b, float* c,
                  Eigen::Index ldc);

  // Until ThawOperands, a product whose `a` is exactly this block (address, rows × cols stored,
  // leading dimension ld) uses one bf16 rounding made now. A no-op in fp32. The block must not
  // change while frozen: ThawOperands re-rounds it and throws std::logic_error if it did.
  void FreezeOperand(const float* a, Eigen::Index rows, Eigen::Index cols, Eigen::Index ld);
  void ThawOperands();

  // The implementation oneDNN chose for the most recent product (e.g. "brg:avx512_core").
  const char* last_kernel() const;
  // Primitives created so far (bounded: batch-like dimensions run in fixed-size pieces).
  size_t primitives() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace im3hrl::algorithms::nn
