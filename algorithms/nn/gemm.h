// algorithms/nn/gemm.h — C += op(A)·op(B) on Eigen's own GEMM kernel, allocation-free.
// Eigen's public product API heap-allocates its packing buffers (≈ 256 KiB at our sizes, above
// EIGEN_STACK_ALLOCATION_LIMIT) on every product. GemmWorkspace owns those buffers and calls the
// same kernel (Eigen 3.4's internal general_matrix_matrix_product) with them, so a product
// allocates only the first time a size is seen. The arithmetic is the one `noalias() +=` uses,
// hence the same bits. The "onednn" backend (GemmConfig) runs the same products on oneDNN's
// matmul instead, in fp32 or with bf16 inputs (onednn_gemm.h). Single-threaded; one workspace per
// owner (not shared between threads). Copying a workspace copies its configuration only (buffers
// and cached primitives are not state).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "algorithms/nn/gemm_config.h"

namespace im3hrl::algorithms::nn {

enum class Op { kNone, kTranspose };

class OneDnnGemm;

class GemmWorkspace {
 public:
  explicit GemmWorkspace(GemmConfig config = {});
  ~GemmWorkspace();
  GemmWorkspace(const GemmWorkspace& other);
  GemmWorkspace& operator=(const GemmWorkspace& other);
  GemmWorkspace(GemmWorkspace&&) noexcept;
  GemmWorkspace& operator=(GemmWorkspace&&) noexcept;

  const GemmConfig& config() const { return config_; }

  // c += op(a) · op(b). All operands are column-major blocks with unit inner stride (any outer
  // stride); shapes must agree (checked). Products with a single row or column use Eigen's
  // GEMV path on the eigen backend, which needs no packing buffer.
  void AddProduct(const Eigen::Ref<const Eigen::MatrixXf>& a, Op op_a,
                  const Eigen::Ref<const Eigen::MatrixXf>& b, Op op_b,
                  Eigen::Ref<Eigen::MatrixXf> c);

  // On the onednn bf16 backend, products whose `a` is exactly this block reuse one bf16 rounding
  // of it until ThawOperands (which throws std::logic_error if the block changed meanwhile). Same
  // bits as without; a no-op on every other backend and precision (OneDnnGemm::FreezeOperand).
  void FreezeOperand(const Eigen::Ref<const Eigen::MatrixXf>& a);
  void ThawOperands();

  // Sizes the packing buffers for every product of at most (m × k)·(k × n) now (they otherwise
  // grow on demand; Eigen's block sizes grow with m, n and k, so the largest shape covers all).
  // Nothing on the onednn backend (its primitives are created per shape on first use).
  void Reserve(Eigen::Index m, Eigen::Index n, Eigen::Index k);

  // Floats held by the packing buffers (for diagnostics).
  Eigen::Index buffer_floats() const { return pack_a_.size() + pack_b_.size(); }

  // oneDNN's implementation of the last product ("eigen" on the eigen backend), and the number
  // of oneDNN primitives this workspace holds (0 on eigen).
  const char* last_kernel() const;
  size_t onednn_primitives() const;

 private:
  GemmConfig config_;
  std::unique_ptr<OneDnnGemm> onednn_;
  Eigen::VectorXf pack_a_;
  Eigen::VectorXf pack_b_;
};

}  // namespace im3hrl::algorithms::nn
