#include "algorithms/nn/gemm.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "algorithms/nn/onednn_gemm.h"
#include "engine/core/check.h"

// The direct kernel call below is written against Eigen 3.4's internal interface; any other
// version uses the public API (correct, but it allocates packing buffers per product, which the
// allocation test reports).
#if EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4
#define IM3HRL_NN_DIRECT_GEMM 1
#else
#define IM3HRL_NN_DIRECT_GEMM 0
#endif

namespace im3hrl::algorithms::nn {
namespace {

// Eigen sizes its GEMM blocks (the depth kc of each partial sum) from the cache sizes it reads
// from CPUID at run time, so the summation order — hence the result bits — would depend on the
// machine even for one binary. Fix them before main, for every Eigen product in the process.
// The values are those of the reference VM (AMD EPYC Zen 5: 48 KiB L1d, 1 MiB L2), so its
// blocking, speed and recorded results are unchanged.
constexpr std::ptrdiff_t kL1CacheBytes = 49152;
constexpr std::ptrdiff_t kL2CacheBytes = 1048576;
constexpr std::ptrdiff_t kL3CacheBytes = 532676608;
const bool kCacheSizesFixed = [] {
  Eigen::setCpuCacheSizes(kL1CacheBytes, kL2CacheBytes, kL3CacheBytes);
  return true;
}();

using Eigen::Index;
using ConstMap = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;

// c += op(a)·op(b) through Eigen's expression API.
void AddProductPublic(const ConstMap& a, Op op_a, const ConstMap& b, Op op_b,
                      Eigen::Ref<Eigen::MatrixXf> c) {
  if (op_a == Op::kNone && op_b == Op::kNone) c.noalias() += a * b;
  if (op_a == Op::kNone && op_b == Op::kTranspose) c.noalias() += a * b.transpose();
  if (op_a == Op::kTranspose && op_b == Op::kNone) c.noalias() += a.transpose() * b;
  if (op_a == Op::kTranspose && op_b == Op::kTranspose) {
    c.noalias() += a.transpose() * b.transpose();
  }
}

#if IM3HRL_NN_DIRECT_GEMM
// Eigen's cache blocking for an (m × n × k) product, pointing at buffers we own.
class Blocking : public Eigen::internal::level3_blocking<float, float> {
 public:
  Blocking(Index m, Index n, Index k, Eigen::VectorXf& pack_a, Eigen::VectorXf& pack_b) {
    this->m_mc = m;
    this->m_nc = n;
    this->m_kc = k;
    Eigen::internal::computeProductBlockingSizes<float, float, 1, Index>(this->m_kc, this->m_mc,
                                                                         this->m_nc, 1);
    const Index size_a = this->m_kc * this->m_mc;
    const Index size_b = this->m_kc * this->m_nc;
    if (pack_a.size() < size_a) pack_a.resize(size_a);
    if (pack_b.size() < size_b) pack_b.resize(size_b);
    this->m_blockA = pack_a.data();
    this->m_blockB = pack_b.data();
  }
};

template <int kOrderA, int kOrderB>
void RunKernel(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
               float* c, Index ldc, Eigen::VectorXf& pack_a, Eigen::VectorXf& pack_b) {
  Blocking blocking(m, n, k, pack_a, pack_b);
  Eigen::internal::general_matrix_matrix_product<Index, float, kOrderA, false, float, kOrderB,
                                                 false, Eigen::ColMajor, 1>::run(m, n, k, a, lda, b,
                                                                                 ldb, c, 1, ldc,
                                                                                 1.0f, blocking,
                                                                                 nullptr);
}

// Eigen's lhs packing of a whole column-major block as one depth block (kc = cols): its row
// panels of Traits::mr rows follow each other, so the rows from i on (i a multiple of mr) start
// at packed + i·cols — exactly what general_matrix_matrix_product packs for an mc-row panel
// starting at row i when its blocking keeps kc = depth.
using Traits = Eigen::internal::gebp_traits<float, float>;
using ColMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;

void PackLhs(const float* a, Index lda, Index rows, Index cols, float* packed) {
  Eigen::internal::gemm_pack_lhs<float, Index, ColMapper, Traits::mr, Traits::LhsProgress,
                                 Traits::LhsPacket4Packing, Eigen::ColMajor>
      pack;
  pack(packed, ColMapper(a, lda), cols, rows);
}

// c += a·op(b) with `a` packed by PackLhs: the kernel's own loop, less its lhs packing. Returns
// false, doing nothing, where this shape's blocking splits the depth or cuts row panels off the
// mr grid (the packing would then differ); the caller takes the ordinary path. Each (row panel,
// column block) of c is one kernel call over the whole depth, so their order does not matter
// and each packed rhs block serves every row panel.
template <int kOrderB>
bool RunPrepacked(Index m, Index n, Index k, const float* packed_a, const float* b, Index ldb,
                  float* c, Index ldc, Eigen::VectorXf& pack_a, Eigen::VectorXf& pack_b) {
  Blocking blocking(m, n, k, pack_a, pack_b);
  const Index mc = std::min(m, blocking.mc()), nc = std::min(n, blocking.nc());
  if (blocking.kc() != k || (mc != m && mc % Traits::mr != 0)) return false;
  using RhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, kOrderB>;
  using ResMapper = Eigen::internal::blas_data_mapper<float, Index, Eigen::ColMajor>;
  Eigen::internal::gemm_pack_rhs<float, Index, RhsMapper, Traits::nr, kOrderB> pack_rhs;
  Eigen::internal::gebp_kernel<float, float, Index, ResMapper, Traits::mr, Traits::nr, false, false>
      gebp;
  const RhsMapper rhs(b, ldb);
  const ResMapper res(c, ldc);
  for (Index j = 0; j < n; j += nc) {
    const Index cols = std::min(nc, n - j);
    pack_rhs(blocking.blockB(), rhs.getSubMapper(0, j), k, cols);
    for (Index i = 0; i < m; i += mc) {
      gebp(res.getSubMapper(i, j), packed_a + i * k, blocking.blockB(), std::min(mc, m - i), k,
           cols, 1.0f);
    }
  }
  return true;
}
#endif

}  // namespace

GemmWorkspace::GemmWorkspace(GemmConfig config) : config_(config) {
  if (config_.backend == GemmBackend::kOneDnn) {
    onednn_ = std::make_unique<OneDnnGemm>(config_.precision);
  } else {
    IM3HRL_DEMAND(config_.precision == Precision::kFp32, "bf16 needs the onednn backend");
  }
}

GemmWorkspace::~GemmWorkspace() = default;
GemmWorkspace::GemmWorkspace(GemmWorkspace&&) noexcept = default;
GemmWorkspace& GemmWorkspace::operator=(GemmWorkspace&&) noexcept = default;

GemmWorkspace::GemmWorkspace(const GemmWorkspace& other) : GemmWorkspace(other.config_) {}

GemmWorkspace& GemmWorkspace::operator=(const GemmWorkspace& other) {
  if (this != &other) *this = GemmWorkspace(other.config_);
  return *this;
}

const char* GemmWorkspace::last_kernel() const {
  return onednn_ ? onednn_->last_kernel() : "eigen";
}

size_t GemmWorkspace::onednn_primitives() const { return onednn_ ? onednn_->primitives() : 0; }

const GemmWorkspace::PackedOperand* GemmWorkspace::FindPacked(
    const Eigen::Ref<const Eigen::MatrixXf>& a) const {
  for (size_t i = 0; i < packed_count_; ++i) {
    const PackedOperand& p = packed_[i];
    if (p.data == a.data() && p.rows == a.rows() && p.cols == a.cols() && p.ld == a.outerStride())
      return &p;
  }
  return nullptr;
}

void GemmWorkspace::FreezeOperand(const Eigen::Ref<const Eigen::MatrixXf>& a) {
  if (a.size() == 0) return;
  if (onednn_) {
    onednn_->FreezeOperand(a.data(), a.rows(), a.cols(), a.outerStride());
    return;
  }
#if IM3HRL_NN_DIRECT_GEMM
  // A single row takes the GEMV path, which packs nothing.
  if (a.rows() < 2 || FindPacked(a) != nullptr) return;
  if (packed_count_ == packed_.size()) packed_.emplace_back();
  PackedOperand& p = packed_[packed_count_++];
  p.data = a.data();
  p.rows = a.rows();
  p.cols = a.cols();
  p.ld = a.outerStride();
  if (p.packed.size() < a.size()) p.packed.resize(a.size());
  PackLhs(a.data(), p.ld, p.rows, p.cols, p.packed.data());
#endif
}

void GemmWorkspace::ThawOperands() {
  if (onednn_) {
    onednn_->ThawOperands();
    return;
  }
#if IM3HRL_NN_DIRECT_GEMM
  const size_t count = packed_count_;
  packed_count_ = 0;
  // A frozen block that changed would have been multiplied stale: fail loudly, never silently.
  for (size_t i = 0; i < count; ++i) {
    const PackedOperand& p = packed_[i];
    const Index size = p.rows * p.cols;
    if (check_.size() < size) check_.resize(size);
    PackLhs(p.data, p.ld, p.rows, p.cols, check_.data());
    if (std::memcmp(check_.data(), p.packed.data(), sizeof(float) * size) != 0) {
      throw std::logic_error("a frozen GEMM operand (" + std::to_string(p.rows) + "x" +
                             std::to_string(p.cols) + ") changed while it was frozen");
    }
  }
#endif
}

void GemmWorkspace::Reserve(Index m, Index n, Index k) {
  if (onednn_) return;
#if IM3HRL_NN_DIRECT_GEMM
  if (m > 1 && n > 1 && k > 0) Blocking blocking(m, n, k, pack_a_, pack_b_);
#else
  (void)m, (void)n, (void)k;
#endif
}

void GemmWorkspace::AddProduct(const Eigen::Ref<const Eigen::MatrixXf>& a, Op op_a,
                               const Eigen::Ref<const Eigen::MatrixXf>& b, Op op_b,
                               Eigen::Ref<Eigen::MatrixXf> c) {
  const Index m = op_a == Op::kNone ? a.rows() : a.cols();
  const Index k = op_a == Op::kNone ? a.cols() : a.rows();
  const Index k_b = op_b == Op::kNone ? b.rows() : b.cols();
  const Index n = op_b == Op::kNone ? b.cols() : b.rows();
  IM3HRL_DEMAND(k == k_b && c.rows() == m && c.cols() == n,
                "GEMM shapes: op(a) " << m << "x" << k << ", op(b) " << k_b << "x" << n << ", c "
                                      << c.rows() << "x" << c.cols());
  if (m == 0 || n == 0 || k == 0) return;
  if (onednn_) {
    onednn_->AddProduct(m, n, k, a.data(), a.outerStride(), op_a == Op::kTranspose, b.data(),
                        b.outerStride(), op_b == Op::kTranspose, c.data(), c.outerStride());
    return;
  }
  const ConstMap a_map(a.data(), a.rows(), a.cols(), Eigen::OuterStride<>(a.outerStride()));
  const ConstMap b_map(b.data(), b.rows(), b.cols(), Eigen::OuterStride<>(b.outerStride()));
#if IM3HRL_NN_DIRECT_GEMM
  if (m > 1 && n > 1) {
    // A column-major operand used transposed is a row-major operand with the same stride.
    constexpr int kCol = Eigen::ColMajor;
    constexpr int kRow = Eigen::RowMajor;
    const float* pa = a.data();
    const float* pb = b.data();
    const Index lda = a.outerStride();
    const Index ldb = b.outerStride();
    float* pc = c.data();
    const Index ldc = c.outerStride();
    const PackedOperand* packed = op_a == Op::kNone ? FindPacked(a) : nullptr;
    if (packed != nullptr &&
        (op_b == Op::kNone ? RunPrepacked<kCol>(m, n, k, packed->packed.data(), pb, ldb, pc, ldc,
                                                pack_a_, pack_b_)
                           : RunPrepacked<kRow>(m, n, k, packed->packed.data(), pb, ldb, pc, ldc,
                                                pack_a_, pack_b_))) {
      ++prepacked_products_;
      return;
    }
    if (op_a == Op::kNone && op_b == Op::kNone) {
      RunKernel<kCol, kCol>(m, n, k, pa, lda, pb, ldb, pc, ldc, pack_a_, pack_b_);
    } else if (op_a == Op::kNone) {
      RunKernel<kCol, kRow>(m, n, k, pa, lda, pb, ldb, pc, ldc, pack_a_, pack_b_);
    } else if (op_b == Op::kNone) {
      RunKernel<kRow, kCol>(m, n, k, pa, lda, pb, ldb, pc, ldc, pack_a_, pack_b_);
    } else {
      RunKernel<kRow, kRow>(m, n, k, pa, lda, pb, ldb, pc, ldc, pack_a_, pack_b_);
    }
    return;
  }
#endif
  AddProductPublic(a_map, op_a, b_map, op_b, c);
}

}  // namespace im3hrl::algorithms::nn
