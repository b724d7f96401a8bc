// Tests for the GEMM backends (algorithms/nn/gemm.h, onednn_gemm.h) and bf16 rounding (bf16.h):
// rounding on hand-computed cases; the oneDNN backend against Eigen's products for every
// transpose combination, thin and strided shapes and accumulation; bf16 products against exact
// products of the rounded inputs; frozen operands (kept roundings, kept Eigen packings) give the
// same bits; bits independent of the OpenMP thread count; an MLP on oneDNN against the
// finite-difference-checked Eigen MLP; spec validation of the choice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "algorithms/learners/ddpg.h"
#include "algorithms/nn/bf16.h"
#include "algorithms/nn/gemm.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/nn/mlp.h"
#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/rng.h"

#if IM3HRL_TEST_OPENMP
#include <omp.h>
#endif

namespace im3hrl::algorithms::nn {
namespace {

#define IM3HRL_NEEDS_ONEDNN() \
  if (!OneDnnAvailable()) GTEST_SKIP() << "this build has no oneDNN backend"

Eigen::MatrixXf RandomMatrix(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

float FromBits(uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

TEST(Bf16Test, RoundsToNearestWithTiesToEven) {
  EXPECT_EQ(ToBf16(1.0f), 0x3F80);
  EXPECT_EQ(ToBf16(-2.0f), 0xC000);
  EXPECT_EQ(ToBf16(0.0f), 0x0000);
  EXPECT_EQ(ToBf16(-0.0f), 0x8000);
  // bf16 keeps 7 mantissa bits: 1 + 2⁻⁸ is halfway between 1 and 1 + 2⁻⁷ → even (1).
  EXPECT_EQ(ToBf16(FromBits(0x3F808000)), 0x3F80);
  // 1 + 2⁻⁷ + 2⁻⁸ is halfway between 1 + 2⁻⁷ (odd) and 1 + 2⁻⁶ → even (up).
  EXPECT_EQ(ToBf16(FromBits(0x3F818000)), 0x3F82);
  EXPECT_EQ(ToBf16(FromBits(0x3F808001)), 0x3F81);    // just above halfway → up
  EXPECT_EQ(ToBf16(FromBits(0x3F807FFF)), 0x3F80);    // just below → down
  EXPECT_EQ(FromBf16(ToBf16(3.140625f)), 3.140625f);  // exactly representable: unchanged
}

TEST(Bf16Test, KeepsInfinitiesAndNaNsAndOverflowsToInfinity) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(ToBf16(inf), 0x7F80);
  EXPECT_EQ(ToBf16(-inf), 0xFF80);
  EXPECT_TRUE(std::isnan(FromBf16(ToBf16(std::numeric_limits<float>::quiet_NaN()))));
  // A NaN whose payload sits only in the low 16 bits would round to infinity without the guard.
  EXPECT_TRUE(std::isnan(FromBf16(ToBf16(FromBits(0x7F800001)))));
  EXPECT_EQ(ToBf16(std::numeric_limits<float>::max()), 0x7F80);  // beyond bf16's largest
}

TEST(Bf16Test, BlockConversionCompactsAStridedBlock) {
  const float source[] = {1, 2, -1, 3, 4, -1};  // 2 × 2 with ld 3 (the -1 are outside)
  uint16_t target[4];
  BlockToBf16(source, 2, 2, 3, target);
  EXPECT_EQ(FromBf16(target[0]), 1.0f);
  EXPECT_EQ(FromBf16(target[1]), 2.0f);
  EXPECT_EQ(FromBf16(target[2]), 3.0f);
  EXPECT_EQ(FromBf16(target[3]), 4.0f);
}

struct ProductCase {
  int m, n, k;
  Op op_a, op_b;
};

// c0 + op(a)·op(b) computed by both backends from the same c0.
void CompareWithEigen(const ProductCase& p, engine::Rng& rng, int pad) {
  const bool ta = p.op_a == Op::kTranspose, tb = p.op_b == Op::kTranspose;
  // Stored operands with `pad` extra rows, used through blocks: a non-unit outer stride.
  const Eigen::MatrixXf a_full = RandomMatrix((ta ? p.k : p.m) + pad, ta ? p.m : p.k, rng);
  const Eigen::MatrixXf b_full = RandomMatrix((tb ? p.n : p.k) + pad, tb ? p.k : p.n, rng);
  const Eigen::MatrixXf c0 = RandomMatrix(p.m + pad, p.n, rng);
  const auto a = a_full.topRows(a_full.rows() - pad);
  const auto b = b_full.topRows(b_full.rows() - pad);
  Eigen::MatrixXf c_eigen = c0, c_onednn = c0;
  GemmWorkspace eigen;
  GemmWorkspace onednn({GemmBackend::kOneDnn, Precision::kFp32});
  eigen.AddProduct(a, p.op_a, b, p.op_b, c_eigen.topRows(p.m));
  onednn.AddProduct(a, p.op_a, b, p.op_b, c_onednn.topRows(p.m));
  // fp32 sums of k products in different orders: a few ulps of √k-scaled magnitudes.
  const double tolerance = 1e-5 * std::sqrt(static_cast<double>(p.k)) * 4;
  EXPECT_LT((c_eigen - c_onednn).cwiseAbs().maxCoeff(), tolerance)
      << p.m << "x" << p.n << "x" << p.k << " ta=" << ta << " tb=" << tb << " pad=" << pad;
  // The padding rows of c are not written.
  if (pad > 0) {
    EXPECT_TRUE(c_onednn.bottomRows(pad) == c0.bottomRows(pad));
  }
  // It really adds: the product is not zero, so c moved away from c0.
  EXPECT_GT((c_onednn - c0).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(OneDnnGemmTest, Fp32MatchesEigenForEveryTransposeThinAndStridedShapes) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(1, "onednn_vs_eigen");
  for (Op op_a : {Op::kNone, Op::kTranspose}) {
    for (Op op_b : {Op::kNone, Op::kTranspose}) {
      for (const ProductCase shape :
           {ProductCase{256, 256, 256, op_a, op_b}, ProductCase{4, 300, 256, op_a, op_b},
            ProductCase{97, 33, 1000, op_a, op_b}, ProductCase{1, 17, 40, op_a, op_b},
            ProductCase{23, 1, 40, op_a, op_b}}) {
        CompareWithEigen(shape, rng, 0);
        CompareWithEigen(shape, rng, 3);
      }
    }
  }
}

// Model rollouts shrink their batch every step: every batch size from 1 to 600 and a long
// reduction must be right, and reuse a bounded set of primitives (pieces of 256 and powers of
// two) instead of one per size.
TEST(OneDnnGemmTest, VaryingBatchSizesAreRightAndReuseABoundedSetOfPrimitives) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(7, "onednn_batches");
  const Eigen::MatrixXf w = RandomMatrix(32, 24, rng);
  const Eigen::MatrixXf x = RandomMatrix(24, 600, rng);
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    GemmWorkspace eigen, onednn({GemmBackend::kOneDnn, precision});
    const double tolerance = precision == Precision::kFp32 ? 1e-5 : 5e-2;
    for (int n = 1; n <= 600; ++n) {
      Eigen::MatrixXf c_eigen = Eigen::MatrixXf::Zero(32, n), c = c_eigen;
      eigen.AddProduct(w, Op::kNone, x.leftCols(n), Op::kNone, c_eigen);
      onednn.AddProduct(w, Op::kNone, x.leftCols(n), Op::kNone, c);
      ASSERT_LT((c - c_eigen).cwiseAbs().maxCoeff(), tolerance) << "n = " << n;
    }
    // Pieces: 256 and 128, 64, ..., 1: at most 9 column widths.
    EXPECT_LE(onednn.onednn_primitives(), 9u) << PrecisionName(precision);
    // A long reduction (a ∂W product over a batch of 1 000) is cut into pieces too.
    Eigen::MatrixXf d = Eigen::MatrixXf::Zero(32, 24), d_eigen = d;
    const Eigen::MatrixXf delta = RandomMatrix(32, 1000, rng), act = RandomMatrix(24, 1000, rng);
    eigen.AddProduct(delta, Op::kNone, act, Op::kTranspose, d_eigen);
    onednn.AddProduct(delta, Op::kNone, act, Op::kTranspose, d);
    // Relative to the largest entry (≈ √1000 / 3): fp32 round-off, or bf16's ≈ 2⁻⁹ per input.
    const double relative = (d - d_eigen).cwiseAbs().maxCoeff() / d_eigen.cwiseAbs().maxCoeff();
    EXPECT_LT(relative, precision == Precision::kFp32 ? 1e-5 : 2e-2) << PrecisionName(precision);
  }
}

TEST(OneDnnGemmTest, Bf16IsTheExactProductOfRoundedInputsAccumulatedInFloat) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(2, "onednn_bf16");
  for (Op op_a : {Op::kNone, Op::kTranspose}) {
    const int m = 64, n = 96, k = 256;
    const Eigen::MatrixXf a = op_a == Op::kNone ? RandomMatrix(m, k, rng) : RandomMatrix(k, m, rng);
    const Eigen::MatrixXf b = RandomMatrix(k, n, rng);
    const Eigen::MatrixXf c0 = RandomMatrix(m, n, rng);
    Eigen::MatrixXf c = c0, c_fp32 = c0;
    GemmWorkspace bf16({GemmBackend::kOneDnn, Precision::kBf16});
    GemmWorkspace fp32({GemmBackend::kOneDnn, Precision::kFp32});
    bf16.AddProduct(a, op_a, b, Op::kNone, c);
    fp32.AddProduct(a, op_a, b, Op::kNone, c_fp32);
    // Exact reference: inputs rounded to bf16, products and sums in double.
    const Eigen::MatrixXd ar =
        a.unaryExpr([](float x) { return FromBf16(ToBf16(x)); }).cast<double>();
    const Eigen::MatrixXd br =
        b.unaryExpr([](float x) { return FromBf16(ToBf16(x)); }).cast<double>();
    const Eigen::MatrixXd expected =
        c0.cast<double>() +
        (op_a == Op::kNone ? Eigen::MatrixXd(ar * br) : Eigen::MatrixXd(ar.transpose() * br));
    // bf16 products are exact in fp32; only the fp32 accumulation rounds (≈ k·2⁻²⁴ relative).
    EXPECT_LT((c.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-4);
    // ... and the rounding of the inputs is visible: fp32 inputs give a different product, by
    // about 2⁻⁸·√k (inputs of magnitude < 1).
    const double difference = (c - c_fp32).cwiseAbs().maxCoeff();
    EXPECT_GT(difference, 1e-4);
    EXPECT_LT(difference, 0.1);
  }
}

#if IM3HRL_TEST_OPENMP
TEST(OneDnnGemmTest, BitsDoNotDependOnTheCallersOpenMpThreadsWhichAreRestored) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(3, "onednn_threads");
  // A long-k product, the shape for which a library would split the reduction across threads.
  const Eigen::MatrixXf a = RandomMatrix(256, 4864, rng), b = RandomMatrix(256, 4864, rng);
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    Eigen::MatrixXf c1 = Eigen::MatrixXf::Zero(256, 256), c3 = c1;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    GemmWorkspace one({GemmBackend::kOneDnn, precision});
    one.AddProduct(a, Op::kNone, b, Op::kTranspose, c1);
    omp_set_num_threads(3);
    GemmWorkspace three({GemmBackend::kOneDnn, precision});
    three.AddProduct(a, Op::kNone, b, Op::kTranspose, c3);
    EXPECT_EQ(omp_get_max_threads(), 3);  // the caller's setting is back
    omp_set_num_threads(saved);
    EXPECT_EQ(std::memcmp(c1.data(), c3.data(), sizeof(float) * c1.size()), 0);
  }
}
#endif

TEST(OneDnnGemmTest, CopiedWorkspaceKeepsItsConfigurationAndWorks) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(4, "onednn_copy");
  const Eigen::MatrixXf a = RandomMatrix(8, 5, rng), b = RandomMatrix(5, 6, rng);
  GemmWorkspace original({GemmBackend::kOneDnn, Precision::kBf16});
  GemmWorkspace copy = original;
  EXPECT_EQ(copy.config().backend, GemmBackend::kOneDnn);
  EXPECT_EQ(copy.config().precision, Precision::kBf16);
  Eigen::MatrixXf c1 = Eigen::MatrixXf::Zero(8, 6), c2 = c1;
  original.AddProduct(a, Op::kNone, b, Op::kNone, c1);
  copy.AddProduct(a, Op::kNone, b, Op::kNone, c2);
  EXPECT_TRUE(c1 == c2);
  EXPECT_STRNE(copy.last_kernel(), "none");
}

// On eigen a frozen operand is packed once; every product must keep the bits of packing it each
// time, over shapes that exercise Eigen's blocking: one panel, row panels cut below m (mc < m, on
// and off the register-block grid), column blocks, a depth beyond one block (kc < k: the kept
// packing cannot serve it, the ordinary path must), tiny and transposed right operands.
TEST(EigenGemmTest, FrozenOperandGivesTheSameBitsOverEigensBlockingsAndAChangeIsReported) {
  engine::Rng rng(8, "eigen_frozen");
  struct Shape {
    int m, k, n;
    bool transpose_b;
  };
  for (const Shape& shape :
       {Shape{200, 60, 37, false}, Shape{5, 3, 2, false}, Shape{400, 256, 20, false},
        Shape{601, 256, 300, false}, Shape{64, 1000, 50, false}, Shape{47, 44, 700, false},
        Shape{2, 200, 800, false}, Shape{230, 200, 96, true}, Shape{1000, 30, 3000, false}}) {
    const int m = shape.m, k = shape.k, n = shape.n;
    Eigen::MatrixXf storage = RandomMatrix(m + 3, k, rng);  // a strided block, as weight views
    const auto a = storage.topRows(m);
    const Eigen::MatrixXf b = shape.transpose_b ? RandomMatrix(n, k, rng) : RandomMatrix(k, n, rng);
    const Op op_b = shape.transpose_b ? Op::kTranspose : Op::kNone;
    GemmWorkspace plain, frozen;
    Eigen::MatrixXf c_plain = RandomMatrix(m, n, rng), c_frozen = c_plain;  // accumulates onto c
    plain.AddProduct(a, Op::kNone, b, op_b, c_plain);
    plain.AddProduct(a, Op::kNone, b, op_b, c_plain);
    frozen.FreezeOperand(a);
    frozen.AddProduct(a, Op::kNone, b, op_b, c_frozen);
    frozen.AddProduct(a, Op::kNone, b, op_b, c_frozen);
    EXPECT_EQ(std::memcmp(c_plain.data(), c_frozen.data(), sizeof(float) * c_plain.size()), 0)
        << m << "x" << k << "x" << n;
    // Used wherever the depth is one block (k = 1000 is two on this build's cache sizes).
    EXPECT_EQ(frozen.prepacked_products(), k == 1000 ? 0 : 2) << m << "x" << k << "x" << n;
    frozen.ThawOperands();
  }
  // Another block at the same address is another operand; transposed, the packing is not used.
  Eigen::MatrixXf a = RandomMatrix(120, 50, rng);
  const Eigen::MatrixXf b = RandomMatrix(50, 40, rng), bt = RandomMatrix(120, 40, rng);
  GemmWorkspace plain, frozen;
  frozen.FreezeOperand(a);
  Eigen::MatrixXf c_top = Eigen::MatrixXf::Zero(60, 40), c_top_plain = c_top;
  frozen.AddProduct(a.topRows(60), Op::kNone, b, Op::kNone, c_top);
  plain.AddProduct(a.topRows(60), Op::kNone, b, Op::kNone, c_top_plain);
  EXPECT_TRUE(c_top == c_top_plain);
  Eigen::MatrixXf c_t = Eigen::MatrixXf::Zero(50, 40), c_t_plain = c_t;
  frozen.AddProduct(a, Op::kTranspose, bt, Op::kNone, c_t);
  plain.AddProduct(a, Op::kTranspose, bt, Op::kNone, c_t_plain);
  EXPECT_TRUE(c_t == c_t_plain);
  EXPECT_EQ(frozen.prepacked_products(), 0);
  frozen.ThawOperands();  // unchanged: no error
  frozen.FreezeOperand(a);
  a(3, 4) += 1.0f;
  EXPECT_THROW(frozen.ThawOperands(), std::logic_error);
  frozen.ThawOperands();  // the failed thaw still thawed
  Eigen::MatrixXf c_after = Eigen::MatrixXf::Zero(120, 40), c_after_plain = c_after;
  frozen.AddProduct(a, Op::kNone, b, Op::kNone, c_after);  // the new values, not the packing
  plain.AddProduct(a, Op::kNone, b, Op::kNone, c_after_plain);
  EXPECT_TRUE(c_after == c_after_plain);
}

TEST(EigenGemmTest, FrozenMlpForwardIsBitIdentical) {
  engine::Rng rng(9, "eigen_frozen_mlp");
  Mlp net({{30, 200, 200, 8}, Activation::kSwish, Activation::kLinear});
  net.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = RandomMatrix(30, 77, rng);
  const Eigen::MatrixXf y = net.Forward(x), y_narrow = net.Forward(x.leftCols(5));
  net.FreezeWeights();
  const Eigen::MatrixXf y_frozen = net.Forward(x), y_narrow_frozen = net.Forward(x.leftCols(5));
  net.ThawWeights();
  EXPECT_EQ(std::memcmp(y.data(), y_frozen.data(), sizeof(float) * y.size()), 0);
  EXPECT_TRUE(y_narrow == y_narrow_frozen);
}

// A frozen operand's kept rounding must give exactly the bits of rounding it at every product;
// an operand changed while frozen must be reported, never multiplied stale in silence.
TEST(OneDnnGemmTest, FrozenOperandGivesTheSameBitsAndAChangeIsReported) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(6, "onednn_frozen");
  Eigen::MatrixXf a = RandomMatrix(200, 60, rng);
  const Eigen::MatrixXf b = RandomMatrix(60, 37, rng);
  GemmWorkspace plain({GemmBackend::kOneDnn, Precision::kBf16});
  GemmWorkspace frozen({GemmBackend::kOneDnn, Precision::kBf16});
  Eigen::MatrixXf c_plain = Eigen::MatrixXf::Zero(200, 37), c_frozen = c_plain;
  plain.AddProduct(a, Op::kNone, b, Op::kNone, c_plain);
  frozen.FreezeOperand(a);
  frozen.AddProduct(a, Op::kNone, b, Op::kNone, c_frozen);
  frozen.AddProduct(a, Op::kNone, b, Op::kNone, c_frozen);
  plain.AddProduct(a, Op::kNone, b, Op::kNone, c_plain);
  EXPECT_EQ(std::memcmp(c_plain.data(), c_frozen.data(), sizeof(float) * c_plain.size()), 0);
  // A sub-block at the same address is another operand: rounded afresh, still the same bits.
  Eigen::MatrixXf c_top = Eigen::MatrixXf::Zero(100, 37), c_top_plain = c_top;
  frozen.AddProduct(a.topRows(100), Op::kNone, b, Op::kNone, c_top);
  plain.AddProduct(a.topRows(100), Op::kNone, b, Op::kNone, c_top_plain);
  EXPECT_TRUE(c_top == c_top_plain);
  frozen.ThawOperands();  // unchanged: no error
  frozen.FreezeOperand(a);
  a(3, 4) += 1.0f;
  EXPECT_THROW(frozen.ThawOperands(), std::logic_error);
  frozen.ThawOperands();  // the failed thaw still thawed
}

TEST(OneDnnGemmTest, FrozenMlpForwardIsBitIdentical) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(7, "onednn_frozen_mlp");
  const MlpConfig shape{{30, 200, 200, 8}, Activation::kSwish, Activation::kLinear};
  for (Precision precision : {Precision::kFp32, Precision::kBf16}) {
    Mlp net(shape, {GemmBackend::kOneDnn, precision});
    net.InitGlorotUniform(rng);
    const Eigen::MatrixXf x = RandomMatrix(30, 77, rng);
    const Eigen::MatrixXf y = net.Forward(x);
    net.FreezeWeights();
    EXPECT_TRUE(net.weights_frozen());
    const Eigen::MatrixXf y_frozen = net.Forward(x);
    const Eigen::MatrixXf y_narrow = net.Forward(x.leftCols(5));
    net.ThawWeights();
    EXPECT_FALSE(net.weights_frozen());
    EXPECT_EQ(std::memcmp(y.data(), y_frozen.data(), sizeof(float) * y.size()), 0)
        << PrecisionName(precision);
    EXPECT_TRUE(y_narrow == net.Forward(x.leftCols(5)));
  }
}

// The Eigen MLP's gradients are checked against finite differences (mlp_test.cc); the oneDNN MLP
// must agree with it to float rounding in fp32 and to bf16 rounding in bf16.
TEST(OneDnnGemmTest, MlpOnOneDnnAgreesWithTheEigenMlp) {
  IM3HRL_NEEDS_ONEDNN();
  engine::Rng rng(5, "onednn_mlp");
  const MlpConfig shape{{40, 64, 64, 3}, Activation::kRelu, Activation::kTanh};
  Mlp eigen(shape);
  eigen.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = RandomMatrix(40, 50, rng), dy = RandomMatrix(3, 50, rng);
  eigen.Forward(x);
  eigen.ZeroGradients();
  const Eigen::MatrixXf eigen_dx = eigen.BackwardWithInputGrad(dy);
  const Eigen::MatrixXf eigen_y = eigen.output();
  // Relative (Frobenius) errors: fp32 rounding ≈ 1e-7, bf16 input rounding ≈ 2⁻⁹ per product
  // grows over three layers to about 1e-2 (measured 2–6e-3); a wrong product gives order one.
  auto relative = [](const Eigen::MatrixXf& got, const Eigen::MatrixXf& want) {
    return (got - want).norm() / want.norm();
  };
  for (const auto& [precision, tolerance] :
       {std::pair{Precision::kFp32, 1e-5}, std::pair{Precision::kBf16, 2e-2}}) {
    Mlp net(shape, {GemmBackend::kOneDnn, precision});
    net.params() = eigen.params();
    net.Forward(x);
    net.ZeroGradients();
    const Eigen::MatrixXf dx = net.BackwardWithInputGrad(dy);
    const char* name = PrecisionName(precision);
    EXPECT_LT(relative(net.output(), eigen_y), tolerance) << name;
    EXPECT_LT(relative(net.grads(), eigen.grads()), tolerance) << name;
    EXPECT_LT(relative(dx, eigen_dx), tolerance) << name;
    if (precision == Precision::kBf16) {
      EXPECT_GT(relative(net.grads(), eigen.grads()), 1e-4);  // bf16 really is in use
    }
    const Eigen::MatrixXf partial = net.InputGradient(dy, 5, 7);
    EXPECT_TRUE(partial == dx.middleRows(5, 7)) << PrecisionName(precision);
  }
}

TEST(OneDnnGemmTest, DdpgUpdatesOnEachBackendAreDeterministic) {
  IM3HRL_NEEDS_ONEDNN();
  const learners::DdpgDims dims{10, 2, 3, 4};
  for (const Precision precision : {Precision::kFp32, Precision::kBf16}) {
    learners::DdpgConfig config;
    config.hidden_units = 32;
    config.nn.backend = GemmBackend::kOneDnn;
    config.nn.precision = precision;
    Eigen::VectorXf params[2];
    for (int run = 0; run < 2; ++run) {
      engine::Rng rng(6, "onednn_ddpg");
      learners::Ddpg ddpg(config, dims, rng);
      replay::TransitionColumns batch;
      batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, 64);
      batch.o = RandomMatrix(10, 64, rng);
      batch.o2 = RandomMatrix(10, 64, rng);
      batch.g = RandomMatrix(3, 64, rng);
      batch.u = RandomMatrix(4, 64, rng);
      batch.descriptor.setZero();
      batch.descriptor.row(0).setOnes();
      batch.r.setConstant(-1.0f);
      ddpg.UpdateNormalizers(batch.o, batch.g);
      for (int i = 0; i < 5; ++i) ddpg.Update(batch, 2);
      params[run] = ddpg.critic().params();
    }
    EXPECT_TRUE(params[0] == params[1]) << PrecisionName(precision);
  }
}

TEST(NnSpecTest, ValidatesNamesAndCombinations) {
  NnSpec spec;
  EXPECT_NO_THROW(spec.Validate());
  spec.precision = Precision::kBf16;  // on eigen
  EXPECT_THROW(spec.Validate(), engine::ConfigError);
  // Unknown names ("cublas", "fp16") are refused by the spec reader, through the Choice tables.
  EXPECT_THROW(engine::ResolveChoice("backend", "cublas", kGemmBackendNames), engine::ConfigError);
  EXPECT_THROW(engine::ResolveChoice("precision", "fp16", kPrecisionNames), engine::ConfigError);
  spec.backend = GemmBackend::kOneDnn;
  if (OneDnnAvailable()) {
    EXPECT_NO_THROW(spec.Validate());
    EXPECT_EQ(spec.Resolve().backend, GemmBackend::kOneDnn);
    EXPECT_EQ(spec.Resolve().precision, Precision::kBf16);
  } else {
    EXPECT_THROW(spec.Validate(), engine::ConfigError);
  }
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
