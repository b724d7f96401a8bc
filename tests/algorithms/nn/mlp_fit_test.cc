// The DDPG-sized fit test: a 96→256→256→256→4 ReLU MLP (the actor's shape at 8 modules) learns a
// fixed nonlinear function of its input with Adam at batch 256, as the DDPG learner uses it.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::nn {
namespace {

// y_k = sin(a_k·x) + (b_k·x)(c_k·x)/2, x ~ U[−1, 1]^96, projections scaled so that each a_k·x
// has unit standard deviation: smooth, but neither linear nor separable in the inputs.
struct Target {
  Eigen::MatrixXf a, b, c;  // 4 × 96
  explicit Target(engine::Rng& rng) : a(4, 96), b(4, 96), c(4, 96) {
    const double scale = std::sqrt(3.0 / 96.0);  // Var(x_i) = 1/3
    for (Eigen::MatrixXf* m : {&a, &b, &c}) {
      for (Eigen::Index i = 0; i < m->size(); ++i) {
        m->data()[i] = static_cast<float>(scale * rng.Normal());
      }
    }
  }
  Eigen::MatrixXf operator()(const Eigen::MatrixXf& x) const {
    const Eigen::MatrixXf pa = a * x, pb = b * x, pc = c * x;
    // std::sin, not Eigen's packet sin: GCC 12 warns (-Wuninitialized, a false positive inside
    // avx512fintrin.h) on Eigen's AVX-512 sine.
    return pa.unaryExpr([](float v) { return std::sin(v); }) + 0.5f * pb.cwiseProduct(pc);
  }
};

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

double RelativeMse(const Eigen::MatrixXf& prediction, const Eigen::MatrixXf& truth) {
  const double variance = (truth.array() - truth.mean()).square().cast<double>().mean();
  return (prediction - truth).array().square().cast<double>().mean() / variance;
}

// Each step draws a fresh batch (no finite training set to overfit: with 96 inputs a fixed set
// of a few thousand samples is memorised long before the function is learnt), so the held-out
// error measures the fit itself. Threshold: held-out MSE below 8 % of the target's variance
// after 600 steps; this build reaches ≈ 4 %, and the best linear map (least squares, computed
// below) leaves ≈ 49 %, so passing needs working hidden layers and their gradients.
TEST(MlpFitTest, DdpgSizedNetworkLearnsAFixedNonlinearTarget) {
  engine::Rng rng(2024, "mlp_fit_test");
  const Target target(rng);
  Mlp mlp({{96, 256, 256, 256, 4}, Activation::kRelu, Activation::kLinear});
  mlp.InitGlorotUniform(rng);
  Adam adam(mlp.num_params(), AdamConfig{1e-3});
  const Eigen::MatrixXf test_x = Uniform(96, 2048, rng);
  const Eigen::MatrixXf test_y = target(test_x);

  Eigen::MatrixXf grad(4, 256);
  for (int step = 0; step < 600; ++step) {
    const Eigen::MatrixXf x = Uniform(96, 256, rng);
    const ConstMatrixMap out = mlp.Forward(x);
    grad = (out - target(x)) * (2.0f / (256 * 4));  // ∂ mean squared error / ∂ output
    mlp.ZeroGradients();
    mlp.Backward(grad);
    adam.Step(mlp.params(), mlp.grads());
  }
  const double network = RelativeMse(mlp.Forward(test_x), test_y);

  Eigen::MatrixXf features(97, 2048);  // least-squares affine fit on the test set itself
  features.topRows(96) = test_x;
  features.row(96).setOnes();
  const Eigen::MatrixXf weights =
      (features * features.transpose()).ldlt().solve(features * test_y.transpose());
  const double linear = RelativeMse(weights.transpose() * features, test_y);

  RecordProperty("relative_mse", std::to_string(network));
  EXPECT_GT(linear, 0.3) << "the target should not be nearly linear";
  EXPECT_LT(network, 0.08) << "linear fit leaves " << linear;
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
