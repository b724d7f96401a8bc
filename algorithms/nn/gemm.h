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
#include <cstdint>
#include <memory>
#include <vector>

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

  // Until ThawOperands, products whose `a` is exactly this block (address, shape, stride; not
  // transposed on eigen) reuse one preparation of it: on eigen its packed panels (the copy Eigen's
  // kernel otherwise makes at every product), on onednn bf16 its bf16 rounding; nothing on onednn
  // fp32. Same bits as without. ThawOperands throws std::logic_error if the block changed.
  void FreezeOperand(const Eigen::Ref<const Eigen::MatrixXf>& a);
  void ThawOperands();

  // Sizes the packing buffers for every product of at most (m × k)·(k × n) now (they otherwise
  // grow on demand; Eigen's block sizes grow with m, n and k, so the largest shape covers all).
  // Nothing on the onednn backend (its primitives are created per shape on first use).
  void Reserve(Eigen::Index m, Eigen::Index n, Eigen::Index k);

  // Floats held by the packing buffers, and products that used a frozen operand's packing on
  // the eigen backend (for diagnostics).
  Eigen::Index buffer_floats() const { return pack_a_.size() + pack_b_.size(); }
  int64_t prepacked_products() const { return prepacked_products_; }

  // oneDNN's implementation of the last product ("eigen" on the eigen backend), and the number
  // of oneDNN primitives this workspace holds (0 on eigen).
  const char* last_kernel() const;
  size_t onednn_primitives() const;

 private:
  // An `a` operand frozen on the eigen backend, packed once as Eigen's kernel packs it.
  struct PackedOperand {
    const float* data = nullptr;
    Eigen::Index rows = 0, cols = 0, ld = 0;
    Eigen::VectorXf packed;
  };
  const PackedOperand* FindPacked(const Eigen::Ref<const Eigen::MatrixXf>& a) const;

  GemmConfig config_;
  std::unique_ptr<OneDnnGemm> onednn_;
  Eigen::VectorXf pack_a_;
  Eigen::VectorXf pack_b_;
  // The first packed_count_ entries are frozen; the others keep their buffers for the next
  // freeze, so a steady state of freezes and thaws allocates nothing.
  std::vector<PackedOperand> packed_;
  size_t packed_count_ = 0;
  Eigen::VectorXf check_;
  int64_t prepacked_products_ = 0;
};

}  // namespace im3hrl::algorithms::nn
