// Tests for algorithms/nn/normalizer.h against the reference's formulas (baselines
// her/normalizer.py): count starts at 1, std floor eps, output clip, worker averaging.
#include "algorithms/nn/normalizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/rng.h"

namespace im3hrl::algorithms::nn {
namespace {

// Hand example, one dimension, samples {1, 3}: count = 1 + 2 = 3, sum = 4, sumsq = 10, so
// mean = 4/3 and std = sqrt(10/3 − 16/9) = sqrt(14/9) — not the plain mean 2 and std 1, because
// the reference's count starts at 1 (a phantom zero sample).
TEST(NormalizerTest, CountStartsAtOneLikeTheReference) {
  RunningNormalizer norm(1, NormalizerConfig{});
  norm.Update(Eigen::RowVector2f(1.0f, 3.0f));
  EXPECT_EQ(norm.mean()[0], 0.0f);  // unchanged until RecomputeStats
  norm.RecomputeStats();
  EXPECT_EQ(norm.count(), 3.0);
  EXPECT_FLOAT_EQ(norm.mean()[0], 4.0f / 3.0f);
  EXPECT_FLOAT_EQ(norm.stddev()[0], static_cast<float>(std::sqrt(14.0 / 9.0)));
}

// Three batches of N(3, 2²)-ish data in 5 dims: the running statistics equal a two-pass
// mean/std over the same data plus one zero sample (the count-1 start).
TEST(NormalizerTest, MatchesTwoPassMeanAndStdWithThePhantomSample) {
  engine::Rng rng(5, "normalizer_test");
  RunningNormalizer norm(5, NormalizerConfig{});
  Eigen::MatrixXd all = Eigen::MatrixXd::Zero(5, 1);  // the phantom zero sample
  for (int batch = 0; batch < 3; ++batch) {
    Eigen::MatrixXf v(5, 100);
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      v.data()[i] = static_cast<float>(3.0 + (i % 5) + 2.0 * rng.Normal());
    }
    norm.Update(v);
    norm.RecomputeStats();
    Eigen::MatrixXd grown(5, all.cols() + 100);
    grown << all, v.cast<double>();
    all = grown;
  }
  const Eigen::VectorXd mean = all.rowwise().mean();
  const Eigen::VectorXd stddev = ((all.colwise() - mean).array().square().rowwise().mean()).sqrt();
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(norm.mean()[i], mean[i], 1e-6 * std::abs(mean[i]));
    EXPECT_NEAR(norm.stddev()[i], stddev[i], 1e-5 * stddev[i]);
  }
}

TEST(NormalizerTest, StdIsFlooredAtEpsAndOutputIsClipped) {
  RunningNormalizer norm(2, NormalizerConfig{0.01, 5.0});
  Eigen::MatrixXf constant(2, 1000);
  constant.row(0).setConstant(0.0f);  // zero variance, mean ≈ 0
  constant.row(1).setConstant(7.0f);
  norm.Update(constant);
  norm.RecomputeStats();
  EXPECT_FLOAT_EQ(norm.stddev()[0], 0.01f);
  Eigen::MatrixXf v(2, 2);
  v << 0.02f, -1.0f, 7.0f, 1e6f;
  Eigen::MatrixXf out(2, 2);
  norm.Normalize(v, out);
  EXPECT_NEAR(out(0, 0), 2.0f, 1e-4f);  // 0.02 / 0.01
  EXPECT_EQ(out(0, 1), -5.0f);          // −100 clipped
  EXPECT_EQ(out(1, 1), 5.0f);
  float one[2] = {0.02f, 7.0f}, one_out[2];
  norm.NormalizeOne(one, one_out);
  EXPECT_EQ(one_out[0], out(0, 0));
}

// Workers: the reference MPI-averages the pending sums and counts of all workers. Merging two
// workers' pending statistics and scaling by 1/2 folds exactly that average into the totals.
TEST(NormalizerTest, MergeAndScaleGiveTheReferenceWorkerAverage) {
  RunningNormalizer worker_a(1, NormalizerConfig{}), worker_b(1, NormalizerConfig{});
  worker_a.Update(Eigen::RowVector2f(1.0f, 2.0f));
  worker_b.Update(Eigen::RowVector2f(5.0f, 6.0f));
  worker_a.Merge(worker_b);
  worker_a.ScalePending(0.5);
  worker_a.RecomputeStats();
  // Averaged: sum (3 + 11)/2 = 7, sumsq (5 + 61)/2 = 33, count 1 + 2 = 3.
  EXPECT_EQ(worker_a.count(), 3.0);
  EXPECT_EQ(worker_a.sum()[0], 7.0);
  EXPECT_EQ(worker_a.sumsq()[0], 33.0);
  EXPECT_FLOAT_EQ(worker_a.mean()[0], 7.0f / 3.0f);
}

}  // namespace
}  // namespace im3hrl::algorithms::nn
