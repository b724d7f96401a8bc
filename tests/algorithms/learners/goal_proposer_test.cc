#include "algorithms/learners/goal_proposer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace im3hrl::algorithms::learners {
namespace {

DdpgConfig Small() {
  DdpgConfig config;
  config.hidden_layers = 2;
  config.hidden_units = 64;
  return config;
}

// One module, one state, goals in [−1, 1]² with offset 0 and scale 1: only goals within 0.3 of
// p are "achieved" (r = 0, else −1), and the rows carry the outcome (no bootstrap, the
// per-proposal reading). The critic must learn that value and the actor must then propose
// goals near p, the goal of highest value: the actor gradient flows through the goal map.
TEST(GoalProposer, ProposesTheGoalOfHighestValue) {
  const DdpgDims dims{3, 1, 2, 0};
  engine::Rng init(1, "init");
  GoalProposer proposer(Small(), dims, init);
  const float p[2] = {0.5f, -0.4f};
  const int n = 256;
  replay::TransitionColumns rows;
  rows.Resize(dims.obs, dims.goal, dims.descriptor, 0, n);
  ProposerBatch batch{&rows, Eigen::MatrixXf::Zero(2, n), Eigen::MatrixXf::Ones(2, n)};
  const float obs[3] = {0.2f, -0.1f, 0.3f};
  engine::Rng rng(2, "rows");
  for (int step = 0; step < 600; ++step) {
    for (int j = 0; j < n; ++j) {
      rows.o.col(j) << obs[0], obs[1], obs[2];
      rows.o2.col(j) = rows.o.col(j);
      rows.descriptor(0, j) = 1.0f;
      const float g0 = static_cast<float>(rng.Uniform(-1, 1)),
                  g1 = static_cast<float>(rng.Uniform(-1, 1));
      rows.g.col(j) << g0, g1;
      rows.r(0, j) = std::hypot(g0 - p[0], g1 - p[1]) < 0.3f ? 0.0f : -1.0f;
    }
    if (step == 0) proposer.UpdateNormalizers(rows.o, rows.g);
    proposer.Update(batch, 2, /*bootstrap=*/false);
  }
  const float d[1] = {1.0f};
  float u[2];
  proposer.Act(obs, d, u);
  EXPECT_LT(std::hypot(u[0] - p[0], u[1] - p[1]), 0.3f) << u[0] << ", " << u[1];
  const float near_p[2] = {p[0], p[1]}, far[2] = {-p[0], -p[1]};
  EXPECT_GT(proposer.Value(obs, d, near_p), proposer.Value(obs, d, far) + 0.5f);
}

// Bootstrapped (eq. 18): y = r + γ·Q′(s′, g) with the same g. On a chain where r = 0 only at the
// last state and the goal is irrelevant, Q_h(s_k) must approach the discounted return −Σγ^i.
TEST(GoalProposer, BootstrappedTargetsReachTheDiscountedReturn) {
  const DdpgDims dims{1, 1, 1, 0};
  DdpgConfig config = Small();
  config.polyak = 0.5;
  engine::Rng init(3, "init");
  GoalProposer proposer(config, dims, init);
  const int n = 64;
  replay::TransitionColumns rows;
  rows.Resize(dims.obs, dims.goal, dims.descriptor, 0, n);
  ProposerBatch batch{&rows, Eigen::MatrixXf::Zero(1, n), Eigen::MatrixXf::Ones(1, n)};
  // States 0..4 (s = k / 4); the step from 3 to 4 and 4 to 4 is rewarded 0, all others −1.
  for (int j = 0; j < n; ++j) {
    const int k = j % 5;
    rows.o(0, j) = k / 4.0f;
    rows.o2(0, j) = std::min(k + 1, 4) / 4.0f;
    rows.descriptor(0, j) = 1.0f;
    rows.g(0, j) = 0.0f;
    rows.r(0, j) = k >= 3 ? 0.0f : -1.0f;
  }
  proposer.UpdateNormalizers(rows.o, rows.g);
  for (int step = 0; step < 3000; ++step) {
    proposer.Update(batch, 1, /*bootstrap=*/true);
    if (step % 10 == 9) proposer.UpdateTargets();
  }
  const float d[1] = {1.0f}, g[1] = {0.0f};
  const double gamma = config.gamma;
  for (int k = 0; k < 5; ++k) {
    const float s[1] = {k / 4.0f};
    double expected = 0;
    for (int i = 0; i < 3 - k; ++i) expected -= std::pow(gamma, i);
    EXPECT_NEAR(proposer.Value(s, d, g), expected, 0.15) << "state " << k;
  }
}

// Worker chunks (the chunked sum that shares out over threads and ranks): the same bits on one
// thread and on three, and the serial pass's parameters up to float rounding (the same gradient,
// summed in another order).
TEST(GoalProposer, WorkerChunksGiveOneThreadsBitsAndTheSerialPassUpToRounding) {
  const DdpgDims dims{3, 2, 4, 0};
  const int workers = 4, n = workers * 32;
  replay::TransitionColumns rows;
  rows.Resize(dims.obs, dims.goal, dims.descriptor, 0, n);
  ProposerBatch batch{&rows, Eigen::MatrixXf::Zero(dims.goal, n),
                      Eigen::MatrixXf::Zero(dims.goal, n)};
  engine::Rng rng(4, "rows");
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < dims.obs; ++i) {
      rows.o(i, j) = static_cast<float>(rng.Uniform(-1, 1));
      rows.o2(i, j) = static_cast<float>(rng.Uniform(-1, 1));
    }
    const int m = j % 2;  // module m's slot: goal rows 2m, 2m + 1
    rows.descriptor(m, j) = 1.0f;
    for (int i = 0; i < dims.goal; ++i) rows.g(i, j) = static_cast<float>(rng.Uniform(-1, 1));
    rows.r(0, j) = rng.Uniform() < 0.3 ? 0.0f : -1.0f;
    for (int i = 2 * m; i < 2 * m + 2; ++i) {
      batch.offset(i, j) = static_cast<float>(rng.Uniform(-0.5, 0.5));
      batch.scale(i, j) = 0.5f;
    }
  }
  auto make = [&](bool chunked, int threads) {
    engine::Rng init(5, "init");
    GoalProposer p(Small(), dims, init);
    p.set_worker_chunks(chunked);
    p.set_threads(threads);
    p.UpdateNormalizers(rows.o, rows.g);
    return p;
  };
  GoalProposer serial = make(false, 1), one = make(true, 1), three = make(true, 3);
  const Eigen::VectorXf initial = serial.actor().params();
  for (int step = 0; step < 5; ++step) {
    for (GoalProposer* p : {&serial, &one, &three}) {
      const ProposerStats s = p->Update(batch, workers, /*bootstrap=*/step % 2 == 0);
      EXPECT_TRUE(std::isfinite(s.critic_loss));
    }
  }
  EXPECT_TRUE(one.actor().params() == three.actor().params());
  EXPECT_TRUE(one.critic().params() == three.critic().params());
  EXPECT_GT((one.actor().params() - initial).cwiseAbs().maxCoeff(), 1e-4f);  // it learned
  EXPECT_LT((one.actor().params() - serial.actor().params()).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((one.critic().params() - serial.critic().params()).cwiseAbs().maxCoeff(), 1e-5f);
}

}  // namespace
}  // namespace im3hrl::algorithms::learners
