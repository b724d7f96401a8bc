// Tests for algorithms/nn/mlp.h: gradients against a double-precision finite-difference
// reference for every activation, batch/single-sample consistency, initialisation, a DDPG-sized
// fit, and bit-level determinism (also across threads).
#include "algorithms/nn/mlp.h"

#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <tuple>

#include "algorithms/nn/adam.h"
#include "engine/core/rng.h"
#include "tests/algorithms/nn/reference_mlp.h"

namespace im3hrl::algorithms::nn {
namespace {

using testing::FiniteDifferences;
using testing::MaxScaledError;
using testing::ReferenceForward;

Eigen::MatrixXf RandomMatrix(int rows, int cols, engine::Rng& rng, double lo = -1, double hi = 1) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(lo, hi));
  return m;
}

bool SameBits(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

class MlpGradientTest : public ::testing::TestWithParam<std::tuple<Activation, Activation>> {};

// Loss L = Σ C ⊙ output for a fixed random C, so ∂L/∂output = C. The float analytic gradients
// (parameters and input) must match central differences of the double reference to 1e-4 scaled
// error: float rounding gives ~1e-6 here, while any wrong term gives errors of order one.
TEST_P(MlpGradientTest, ParameterAndInputGradientsMatchDoubleFiniteDifferences) {
  const auto [hidden, output] = GetParam();
  const MlpConfig config{{5, 7, 6, 3}, hidden, output};
  engine::Rng rng(11, "mlp_gradient_test");
  Mlp mlp(config);
  mlp.InitGlorotUniform(rng);
  for (int l = 0; l < mlp.num_layers(); ++l)
    mlp.bias(l) = RandomMatrix(mlp.bias(l).size(), 1, rng, -0.3, 0.3);
  const Eigen::MatrixXf x = RandomMatrix(5, 4, rng, -2, 2);
  const Eigen::MatrixXf c = RandomMatrix(3, 4, rng);

  const Eigen::MatrixXf y = mlp.Forward(x);
  mlp.ZeroGradients();
  const Eigen::MatrixXf input_grad = mlp.BackwardWithInputGrad(c);

  const Eigen::VectorXd params = mlp.params().cast<double>();
  const Eigen::MatrixXd xd = x.cast<double>();
  const Eigen::MatrixXd cd = c.cast<double>();
  // The float forward itself agrees with the exact double forward.
  EXPECT_LT((y.cast<double>() - ReferenceForward(config, params, xd)).cwiseAbs().maxCoeff(), 1e-5);

  const Eigen::VectorXd fd_params = FiniteDifferences(
      [&](const Eigen::VectorXd& p) {
        return (cd.array() * ReferenceForward(config, p, xd).array()).sum();
      },
      params);
  EXPECT_LT(MaxScaledError(mlp.grads().cast<double>(), fd_params), 1e-4);

  const Eigen::VectorXd x_flat = Eigen::Map<const Eigen::VectorXd>(xd.data(), xd.size());
  const Eigen::VectorXd fd_input = FiniteDifferences(
      [&](const Eigen::VectorXd& v) {
        const Eigen::MatrixXd xv = Eigen::Map<const Eigen::MatrixXd>(v.data(), 5, 4);
        return (cd.array() * ReferenceForward(config, params, xv).array()).sum();
      },
      x_flat);
  const Eigen::VectorXd ours_input =
      Eigen::Map<const Eigen::VectorXf>(input_grad.data(), input_grad.size()).cast<double>();
  EXPECT_LT(MaxScaledError(ours_input, fd_input), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(
    AllActivations, MlpGradientTest,
    ::testing::Combine(::testing::Values(Activation::kLinear, Activation::kRelu, Activation::kTanh,
                                         Activation::kSwish),
                       ::testing::Values(Activation::kLinear, Activation::kRelu, Activation::kTanh,
                                         Activation::kSwish)),
    [](const auto& info) {
      return ActivationName(std::get<0>(info.param)) + "_hidden_" +
             ActivationName(std::get<1>(info.param)) + "_output";
    });

TEST(MlpTest, InputGradientSliceMatchesFullInputGradientAndLeavesParameterGradients) {
  engine::Rng rng(3, "mlp_slice_test");
  Mlp mlp({{10, 16, 16, 1}, Activation::kRelu, Activation::kLinear});
  mlp.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = RandomMatrix(10, 32, rng);
  const Eigen::MatrixXf c = RandomMatrix(1, 32, rng);
  mlp.Forward(x);
  mlp.ZeroGradients();
  const Eigen::MatrixXf full = mlp.BackwardWithInputGrad(c);
  mlp.ZeroGradients();
  const Eigen::MatrixXf slice = mlp.InputGradient(c, 6, 4);
  EXPECT_LT((slice - full.middleRows(6, 4)).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_EQ(mlp.grads().cwiseAbs().maxCoeff(), 0.0f);  // the slice path computes no dW, db
}

TEST(MlpTest, BackwardAccumulatesUntilZeroGradients) {
  engine::Rng rng(4, "mlp_accumulate_test");
  Mlp mlp({{6, 8, 2}, Activation::kTanh, Activation::kLinear});
  mlp.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = RandomMatrix(6, 5, rng);
  const Eigen::MatrixXf c = RandomMatrix(2, 5, rng);
  mlp.Forward(x);
  mlp.ZeroGradients();
  mlp.Backward(c);
  const Eigen::VectorXf once = mlp.grads();
  mlp.Backward(c);
  // Twice one pass, up to the rounding of the column-by-column bias sums.
  EXPECT_LT((mlp.grads() - 2.0f * once).cwiseAbs().maxCoeff(), 1e-6f * once.cwiseAbs().maxCoeff());
  EXPECT_GT(once.cwiseAbs().maxCoeff(), 0.0f);
  mlp.ZeroGradients();
  EXPECT_EQ(mlp.grads().cwiseAbs().maxCoeff(), 0.0f);
}

TEST(MlpTest, SingleSampleForwardMatchesBatchForward) {
  engine::Rng rng(5, "mlp_one_test");
  for (Activation hidden : {Activation::kRelu, Activation::kSwish}) {
    Mlp mlp({{96, 256, 256, 256, 4}, hidden, Activation::kTanh});
    mlp.InitGlorotUniform(rng);
    const Eigen::MatrixXf x = RandomMatrix(96, 7, rng);
    const Eigen::MatrixXf batch = mlp.Forward(x);
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXf one(4);
      mlp.ForwardOne(x.col(j).data(), one.data());
      // GEMV and GEMM sum in different orders: equal to float rounding, not bit for bit.
      EXPECT_LT((one - batch.col(j)).cwiseAbs().maxCoeff(), 1e-5f);
    }
    // ForwardOne leaves the batch state alone.
    EXPECT_TRUE(
        SameBits(Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(mlp.output().data(), 28)),
                 Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(batch.data(), 28))));
  }
}

// Glorot-uniform: every weight within ±sqrt(6/(fan_in+fan_out)), variance limit²/3 (uniform),
// zero biases. 256×256 weights give a sample variance within 3 % of limit²/3 (≈ 8 standard
// errors of the variance estimate).
TEST(MlpTest, GlorotInitialisationHasTheReferenceRangeAndVariance) {
  engine::Rng rng(6, "mlp_init_test");
  Mlp mlp({{96, 256, 256, 4}, Activation::kRelu, Activation::kLinear});
  mlp.InitGlorotUniform(rng);
  for (int l = 0; l < mlp.num_layers(); ++l) {
    const auto w = mlp.weight(l);
    const double limit = std::sqrt(6.0 / (w.rows() + w.cols()));
    EXPECT_LE(w.cwiseAbs().maxCoeff(), limit);
    EXPECT_EQ(mlp.bias(l).cwiseAbs().maxCoeff(), 0.0f);
    if (l == 1) {
      const double variance = w.cast<double>().array().square().mean();
      EXPECT_NEAR(variance / (limit * limit / 3), 1.0, 0.03);
    }
  }
  EXPECT_EQ(mlp.num_params(), 96 * 256 + 256 + 256 * 256 + 256 + 256 * 4 + 4);
}

TEST(MlpTest, TruncatedNormalInitialisationStaysWithinTwoSigma) {
  engine::Rng rng(7, "mlp_truncated_test");
  Mlp mlp({{100, 200, 2}, Activation::kSwish, Activation::kLinear});
  mlp.InitTruncatedNormal(rng);
  const double sigma = 1.0 / (2.0 * std::sqrt(100.0));
  EXPECT_LE(mlp.weight(0).cwiseAbs().maxCoeff(), 2 * sigma);
  // A normal truncated at ±2σ has standard deviation 0.880σ.
  const double stddev = std::sqrt(mlp.weight(0).cast<double>().array().square().mean());
  EXPECT_NEAR(stddev / sigma, 0.880, 0.02);
}

// Trains a network of `widths` for `steps` Adam steps on a fixed random regression problem.
Eigen::VectorXf TrainFromSeed(uint64_t seed, int steps) {
  engine::Rng init(seed, "mlp_determinism_init");
  engine::Rng data(seed, "mlp_determinism_data");
  Mlp mlp({{12, 32, 32, 3}, Activation::kRelu, Activation::kTanh});
  mlp.InitGlorotUniform(init);
  Adam adam(mlp.num_params(), AdamConfig{1e-3});
  const Eigen::MatrixXf x = RandomMatrix(12, 64, data);
  const Eigen::MatrixXf y = RandomMatrix(3, 64, data, -0.5, 0.5);
  for (int s = 0; s < steps; ++s) {
    const Eigen::MatrixXf out = mlp.Forward(x);
    mlp.ZeroGradients();
    mlp.Backward((out - y) * (2.0f / 64));
    adam.Step(mlp.params(), mlp.grads());
  }
  return mlp.params();
}

TEST(MlpTest, TrainingIsBitIdenticalForASeedAndDiffersAcrossSeeds) {
  const Eigen::VectorXf a = TrainFromSeed(21, 30);
  EXPECT_TRUE(SameBits(a, TrainFromSeed(21, 30)));
  EXPECT_FALSE(SameBits(a, TrainFromSeed(22, 30)));
}

// Nothing is global: two trainings running concurrently give the single-threaded bits.
TEST(MlpTest, ConcurrentTrainingsMatchSequentialBits) {
  const Eigen::VectorXf sequential = TrainFromSeed(31, 30);
  Eigen::VectorXf first, second;
  std::thread t1([&] { first = TrainFromSeed(31, 30); });
  std::thread t2([&] { second = TrainFromSeed(31, 30); });
  t1.join();
  t2.join();
  EXPECT_TRUE(SameBits(sequential, first));
  EXPECT_TRUE(SameBits(sequential, second));
}

}  // namespace
}  // namespace im3hrl::algorithms::nn

namespace im3hrl::algorithms::nn {
namespace {

// GEMM blocking follows the cache sizes Eigen believes in; they are fixed at start-up so that
// results do not depend on the machine's caches (algorithms/nn/gemm.cc).
TEST(GemmBlocking, CacheSizesAreFixedWhateverTheMachine) {
  EXPECT_EQ(Eigen::l1CacheSize(), 49152);
  EXPECT_EQ(Eigen::l2CacheSize(), 1048576);
  EXPECT_EQ(Eigen::l3CacheSize(), 532676608);
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
