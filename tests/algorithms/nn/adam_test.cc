// Tests for algorithms/nn/adam.h: the TF/baselines update formula, convergence on a quadratic,
// Polyak averaging and gradient sums.
#include "algorithms/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "engine/core/rng.h"

namespace im3hrl::algorithms::nn {
namespace {

// Ten steps on a fixed gradient sequence against the formula evaluated in double:
// lr_t = lr·sqrt(1 − β2ᵗ)/(1 − β1ᵗ), θ −= lr_t·m/(sqrt(v) + ε). Float state keeps 1e-6 relative.
TEST(AdamTest, StepsFollowTheTensorFlowFormula) {
  const int n = 6;
  Adam adam(n, AdamConfig{0.01});
  Eigen::VectorXf theta = Eigen::VectorXf::LinSpaced(n, -1.0f, 1.0f);
  Eigen::VectorXd theta_ref = theta.cast<double>();
  Eigen::VectorXd m = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  for (int t = 1; t <= 10; ++t) {
    Eigen::VectorXf g(n);
    for (int i = 0; i < n; ++i) g[i] = static_cast<float>(std::sin(0.7 * t + i) * (i + 1));
    adam.Step(theta, g);
    const Eigen::VectorXd gd = g.cast<double>();
    m = 0.9 * m + 0.1 * gd;
    v = 0.999 * v + 0.001 * gd.cwiseProduct(gd);
    const double lr_t = 0.01 * std::sqrt(1 - std::pow(0.999, t)) / (1 - std::pow(0.9, t));
    theta_ref.array() -= lr_t * m.array() / (v.array().sqrt() + 1e-8);
  }
  EXPECT_EQ(adam.steps(), 10);
  EXPECT_LT((theta.cast<double>() - theta_ref).cwiseAbs().maxCoeff(), 1e-6);
}

// f(θ) = ½ Σ a_i (θ_i − c_i)² with curvatures spanning 1e-2 … 1e2: Adam's per-coordinate
// scaling reaches the minimum of every coordinate (to 1e-3) within 3000 steps at lr 0.01.
TEST(AdamTest, ConvergesOnAnIllConditionedQuadratic) {
  const int n = 5;
  const Eigen::VectorXf a = (Eigen::VectorXf(n) << 0.01f, 0.1f, 1.0f, 10.0f, 100.0f).finished();
  const Eigen::VectorXf c = (Eigen::VectorXf(n) << 1.0f, -2.0f, 0.5f, 3.0f, -1.0f).finished();
  Eigen::VectorXf theta = Eigen::VectorXf::Zero(n);
  Adam adam(n, AdamConfig{0.01});
  for (int step = 0; step < 3000; ++step) {
    const Eigen::VectorXf grad = a.cwiseProduct(theta - c);
    adam.Step(theta, grad);
  }
  EXPECT_LT((theta - c).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(AdamTest, PolyakUpdateMixesTargetAndSource) {
  Eigen::VectorXf target = Eigen::VectorXf::Constant(3, 2.0f);
  const Eigen::VectorXf source = Eigen::VectorXf::Constant(3, 4.0f);
  PolyakUpdate(target, source, 0.95);
  // 0.95·2 + 0.05·4 = 2.1 (float32 arithmetic of float(0.95) and float(0.05)).
  EXPECT_FLOAT_EQ(target[0], 2.1f);
  PolyakUpdate(target, source, 0.0);  // polyak 0: copy
  EXPECT_EQ(target[1], 4.0f);
  PolyakUpdate(target, Eigen::VectorXf::Zero(3), 1.0);  // polyak 1: frozen
  EXPECT_EQ(target[2], 4.0f);
}

TEST(AdamTest, AddGradientSumsWorkerGradients) {
  Eigen::VectorXf total = Eigen::VectorXf::Zero(2);
  AddGradient(total, Eigen::Vector2f(1.0f, -2.0f));
  AddGradient(total, Eigen::Vector2f(0.5f, 4.0f));
  EXPECT_EQ(total, Eigen::Vector2f(1.5f, 2.0f));
}

}  // namespace
}  // namespace im3hrl::algorithms::nn

namespace im3hrl::algorithms::nn {
namespace {

// A step on slices at once (threads > 1): the same bits as one thread, for sizes that split
// off a 16-float boundary, slices shorter than one, and more threads than slices.
TEST(AdamTest, SlicedStepsGiveTheSameBitsAsOneThread) {
  for (const Eigen::Index n : {5, 37, 1031, 40000}) {
    engine::Rng rng(4, "adam_slices", static_cast<uint64_t>(n));
    Eigen::VectorXf start(n);
    for (Eigen::Index i = 0; i < n; ++i) start[i] = static_cast<float>(rng.Normal());
    std::vector<Eigen::VectorXf> grads(3, Eigen::VectorXf(n));
    for (auto& g : grads) {
      for (Eigen::Index i = 0; i < n; ++i) g[i] = static_cast<float>(rng.Normal() * 1e-2);
    }
    auto run = [&](int threads) {
      Adam adam(n, AdamConfig{1e-3});
      Eigen::VectorXf theta = start;
      for (const auto& g : grads) adam.Step(theta, g, threads);
      return theta;
    };
    const Eigen::VectorXf one = run(1);
    for (const int threads : {2, 3, 8}) {
      const Eigen::VectorXf many = run(threads);
      EXPECT_EQ(std::memcmp(one.data(), many.data(), sizeof(float) * n), 0)
          << n << " values on " << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
