#include "algorithms/nn/onednn_gemm.h"

#include <string>

#include "engine/core/check.h"

#if IM3HRL_HAVE_ONEDNN
#include <omp.h>

#include <cstdint>
#include <cstdlib>
#include <map>
#include <new>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "algorithms/nn/bf16.h"
#include "oneapi/dnnl/dnnl.hpp"
#endif

namespace im3hrl::algorithms::nn {

#if IM3HRL_HAVE_ONEDNN
namespace {

using Eigen::Index;
using dt = dnnl::memory::data_type;

// One OpenMP thread for oneDNN while this object lives; the caller's setting comes back after.
class OneThread {
 public:
  OneThread() : saved_(omp_get_max_threads()) {
    if (saved_ != 1) omp_set_num_threads(1);
  }
  ~OneThread() {
    if (saved_ != 1) omp_set_num_threads(saved_);
  }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;

 private:
  int saved_;
};

struct Shape {
  Index m, n, k, lda, ldb, ldc;
  bool transpose_a, transpose_b;
  bool operator<(const Shape& o) const {
    return std::tie(m, n, k, lda, ldb, ldc, transpose_a, transpose_b) <
           std::tie(o.m, o.n, o.k, o.lda, o.ldb, o.ldc, o.transpose_a, o.transpose_b);
  }
};

struct Product {
  dnnl::matmul primitive;
  dnnl::memory src, weights, dst, scratchpad;
  std::string kernel;
  size_t scratchpad_bytes = 0;
};

// The piece size of the batch-like dimensions: the networks' usual minibatch.
constexpr Index kPiece = kOneDnnColumnPiece;

// Calls f(begin, size) for [0, total) cut into pieces of `piece`, then the remainder in
// descending powers of two (100 → 64, 32, 4).
template <typename F>
void ForEachPiece(Index total, Index piece, F&& f) {
  Index begin = 0;
  for (; begin + piece <= total; begin += piece) f(begin, piece);
  for (Index size = piece / 2; size >= 1; size /= 2) {
    if (begin + size <= total) {
      f(begin, size);
      begin += size;
    }
  }
}

// A frozen `a` operand and its rounding (compact, leading dimension rows).
struct FrozenBlock {
  const float* data = nullptr;
  Index rows = 0, cols = 0, ld = 0;
  std::vector<uint16_t> bf16;
};

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};

}  // namespace

struct OneDnnGemm::State {
  Precision precision;
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  std::map<Shape, Product> products;
  std::unique_ptr<void, FreeDeleter> scratchpad;
  size_t scratchpad_bytes = 0;
  std::vector<uint16_t> a_bf16, b_bf16;
  // The first frozen_count entries are frozen; the rest keep their buffers for the next freeze,
  // so that a steady state of freezes and thaws allocates nothing.
  std::vector<FrozenBlock> frozen;
  size_t frozen_count = 0;
  std::vector<uint16_t> check;
  const Product* last = nullptr;

  const FrozenBlock* FindFrozen(const float* a, Index rows, Index cols, Index ld) const {
    for (size_t i = 0; i < frozen_count; ++i) {
      const FrozenBlock& f = frozen[i];
      if (f.data == a && f.rows == rows && f.cols == cols && f.ld == ld) return &f;
    }
    return nullptr;
  }

  // One product of a cached shape on operands at these addresses.
  void Run(const Shape& shape, const void* a, const void* b, float* c) {
    auto it = products.find(shape);
    if (it == products.end()) it = products.emplace(shape, Create(shape)).first;
    Product& p = it->second;
    if (p.scratchpad_bytes > scratchpad_bytes) {
      // 64-byte alignment, as oneDNN's own allocations.
      const size_t bytes = (p.scratchpad_bytes + 63) / 64 * 64;
      scratchpad.reset(std::aligned_alloc(64, bytes));
      if (scratchpad == nullptr) throw std::bad_alloc();
      scratchpad_bytes = bytes;
    }
    // The C API: dnnl::primitive::execute would build an std::unordered_map of arguments.
    dnnl_memory_set_data_handle(p.src.get(), const_cast<void*>(b));
    dnnl_memory_set_data_handle(p.weights.get(), const_cast<void*>(a));
    dnnl_memory_set_data_handle(p.dst.get(), c);
    dnnl_memory_set_data_handle(p.scratchpad.get(), scratchpad.get());
    const dnnl_exec_arg_t args[] = {{DNNL_ARG_SRC, p.src.get()},
                                    {DNNL_ARG_WEIGHTS, p.weights.get()},
                                    {DNNL_ARG_DST, p.dst.get()},
                                    {DNNL_ARG_SCRATCHPAD, p.scratchpad.get()}};
    const dnnl_status_t status = dnnl_primitive_execute(p.primitive.get(), stream.get(), 4, args);
    if (status != dnnl_success) {
      throw std::runtime_error("oneDNN matmul (" + p.kernel + ") failed with status " +
                               std::to_string(status));
    }
    last = &p;
  }

  // cᵀ (n × m, row-major, ld ldc) = op(b)ᵀ (n × k) · op(a)ᵀ (k × m) + cᵀ. A column-major matrix
  // with leading dimension ld is its transpose in row-major order with the same ld, so
  // op(b)ᵀ has strides {ldb, 1} (b stored k × n) or {1, ldb} (b stored n × k, transposed), and
  // op(a)ᵀ has strides {lda, 1} or {1, lda}.
  Product Create(const Shape& s) const {
    const dt input = precision == Precision::kBf16 ? dt::bf16 : dt::f32;
    using dims = dnnl::memory::dims;
    const dnnl::memory::desc src({s.n, s.k}, input,
                                 s.transpose_b ? dims{1, s.ldb} : dims{s.ldb, 1});
    const dnnl::memory::desc weights({s.k, s.m}, input,
                                     s.transpose_a ? dims{1, s.lda} : dims{s.lda, 1});
    const dnnl::memory::desc dst({s.n, s.m}, dt::f32, dims{s.ldc, 1});
    dnnl::primitive_attr attr;
    dnnl::post_ops accumulate;
    accumulate.append_sum(1.0f);  // dst += product
    attr.set_post_ops(accumulate);
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    const dnnl::matmul::primitive_desc desc(dnnl::matmul::desc(src, weights, dst), attr, engine);
    Product p;
    p.primitive = dnnl::matmul(desc);
    p.kernel = desc.impl_info_str();
    p.scratchpad_bytes = desc.scratchpad_desc().get_size();
    p.src = dnnl::memory(src, engine, DNNL_MEMORY_NONE);
    p.weights = dnnl::memory(weights, engine, DNNL_MEMORY_NONE);
    p.dst = dnnl::memory(dst, engine, DNNL_MEMORY_NONE);
    p.scratchpad = dnnl::memory(desc.scratchpad_desc(), engine, DNNL_MEMORY_NONE);
    return p;
  }
};

OneDnnGemm::OneDnnGemm(Precision precision) : state_(std::make_unique<State>()) {
  state_->precision = precision;
}

OneDnnGemm::~OneDnnGemm() = default;

const char* OneDnnGemm::last_kernel() const {
  return state_->last == nullptr ? "none" : state_->last->kernel.c_str();
}

size_t OneDnnGemm::primitives() const { return state_->products.size(); }

void OneDnnGemm::FreezeOperand(const float* a, Index rows, Index cols, Index ld) {
  State& st = *state_;
  if (st.precision != Precision::kBf16 || st.FindFrozen(a, rows, cols, ld) != nullptr) return;
  if (st.frozen_count == st.frozen.size()) st.frozen.emplace_back();
  FrozenBlock& block = st.frozen[st.frozen_count++];
  block.data = a;
  block.rows = rows;
  block.cols = cols;
  block.ld = ld;
  block.bf16.resize(static_cast<size_t>(rows * cols));
  BlockToBf16(a, rows, cols, ld, block.bf16.data());
}

void OneDnnGemm::ThawOperands() {
  State& st = *state_;
  const size_t count = st.frozen_count;
  st.frozen_count = 0;
  // A frozen block that changed would have been multiplied stale: fail loudly, never silently.
  for (size_t i = 0; i < count; ++i) {
    const FrozenBlock& f = st.frozen[i];
    st.check.resize(f.bf16.size());
    BlockToBf16(f.data, f.rows, f.cols, f.ld, st.check.data());
    if (st.check != f.bf16) {
      throw std::logic_error("a frozen GEMM operand (" + std::to_string(f.rows) + "x" +
                             std::to_string(f.cols) + ") changed while it was frozen");
    }
  }
}

void OneDnnGemm::AddProduct(Index m, Index n, Index k, const float* a, Index lda, bool transpose_a,
                            const float* b, Index ldb, bool transpose_b, float* c, Index ldc) {
  State& st = *state_;
  const void* a_data = a;
  const void* b_data = b;
  if (st.precision == Precision::kBf16) {
    // Stored shapes: a is m × k (k × m transposed), b is k × n (n × k); compact after rounding.
    const Index a_rows = transpose_a ? k : m, a_cols = transpose_a ? m : k;
    const Index b_rows = transpose_b ? n : k, b_cols = transpose_b ? k : n;
    if (const FrozenBlock* f = st.FindFrozen(a, a_rows, a_cols, lda)) {
      a_data = f->bf16.data();
    } else {
      if (static_cast<Index>(st.a_bf16.size()) < a_rows * a_cols) {
        st.a_bf16.resize(a_rows * a_cols);
      }
      BlockToBf16(a, a_rows, a_cols, lda, st.a_bf16.data());
      a_data = st.a_bf16.data();
    }
    if (static_cast<Index>(st.b_bf16.size()) < b_rows * b_cols) st.b_bf16.resize(b_rows * b_cols);
    BlockToBf16(b, b_rows, b_cols, ldb, st.b_bf16.data());
    b_data = st.b_bf16.data();
    lda = a_rows;
    ldb = b_rows;
  }
  const OneThread one_thread;
  // Batch sizes vary (model rollouts shrink their batch every step): one primitive per distinct
  // size would grow the cache without bound. The columns of c (n) are therefore run in pieces
  // of kPiece and a remainder split into powers of two, and a long reduction (k > 2·kPiece, only
  // ever a batch: the ∂W product) likewise, so each product family needs at most a few dozen
  // primitives. Pieces only change which primitive computes which block; the split is a
  // function of the shape, so the bits stay deterministic.
  const size_t element = st.precision == Precision::kBf16 ? sizeof(uint16_t) : sizeof(float);
  const char* a_bytes = static_cast<const char*>(a_data);
  const char* b_bytes = static_cast<const char*>(b_data);
  ForEachPiece(n, kPiece, [&](Index n0, Index nc) {
    auto run_k = [&](Index k0, Index kc) {
      // Offsets in elements into the stored operands: a is m × k (k × m transposed), b is k × n
      // (n × k transposed).
      const Index a_offset = transpose_a ? k0 : k0 * lda;
      const Index b_offset = transpose_b ? n0 + k0 * ldb : k0 + n0 * ldb;
      st.Run(Shape{m, nc, kc, lda, ldb, ldc, transpose_a, transpose_b},
             a_bytes + a_offset * element, b_bytes + b_offset * element, c + n0 * ldc);
    };
    if (k > 2 * kPiece) {
      ForEachPiece(k, kPiece, run_k);
    } else {
      run_k(0, k);
    }
  });
}

#else  // !IM3HRL_HAVE_ONEDNN

struct OneDnnGemm::State {};

OneDnnGemm::OneDnnGemm(Precision) {
  throw engine::InputError("this im3hrl was built without oneDNN (install libdnnl-dev, rebuild)");
}
OneDnnGemm::~OneDnnGemm() = default;
const char* OneDnnGemm::last_kernel() const { return "none"; }
size_t OneDnnGemm::primitives() const { return 0; }
void OneDnnGemm::FreezeOperand(const float*, Eigen::Index, Eigen::Index, Eigen::Index) {}
void OneDnnGemm::ThawOperands() {}
void OneDnnGemm::AddProduct(Eigen::Index, Eigen::Index, Eigen::Index, const float*, Eigen::Index,
                            bool, const float*, Eigen::Index, bool, float*, Eigen::Index) {}

#endif

}  // namespace im3hrl::algorithms::nn
