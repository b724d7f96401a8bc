// Tests for algorithms/ddpg.h: target clipping, the critic's fixed point on a tiny known MDP,
// the actor's optimum on a bandit (sign of ∂Q/∂u and the action_l2 term), worker gradient sums,
// acting (also batched on threads), normalisation switch, validation and determinism.
#include "algorithms/learners/ddpg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "algorithms/nn/gemm_config.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/check.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::learners {
namespace {

using replay::TransitionColumns;

DdpgConfig SmallConfig() {
  DdpgConfig config;
  config.hidden_layers = 2;
  config.hidden_units = 64;
  return config;
}

void FillUniform(Eigen::MatrixXf& m, engine::Rng& rng, double lo = -1, double hi = 1) {
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(lo, hi));
}

TransitionColumns RandomBatch(const DdpgDims& dims, int n, engine::Rng& rng) {
  TransitionColumns batch;
  batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, n);
  FillUniform(batch.o, rng);
  FillUniform(batch.o2, rng);
  FillUniform(batch.g, rng);
  FillUniform(batch.u, rng);
  batch.descriptor.setZero();
  if (dims.descriptor > 0) batch.descriptor.row(0).setOnes();
  for (int j = 0; j < n; ++j) batch.r(0, j) = rng.Bernoulli(0.5) ? -1.0f : 0.0f;
  return batch;
}

// The target critic's output bias forced to ±1000 makes r + γQ′ far outside any clip range, so
// the mean target must sit exactly on the bound of the configured reward convention.
TEST(DdpgTest, TargetClippingHoldsAtTheBoundsOfEachRewardConvention) {
  const DdpgDims dims{5, 2, 3, 2};
  struct Case {
    TargetClip mode;
    float reward, q_bias, expected;
  };
  // 1/(1 − 0.98) = 50 as float.
  for (const Case& c : {Case{TargetClip::kNonpositive, -1.0f, 1000.0f, 0.0f},
                        Case{TargetClip::kNonpositive, -1.0f, -1000.0f, -50.0f},
                        Case{TargetClip::kNonnegative, 1.0f, 1000.0f, 50.0f},
                        Case{TargetClip::kNonnegative, 1.0f, -1000.0f, 0.0f}}) {
    DdpgConfig config = SmallConfig();
    config.target_clip = c.mode;
    engine::Rng rng(1, "ddpg_clip_test");
    Ddpg ddpg(config, dims, rng);
    nn::Mlp& target = ddpg.target_critic();
    target.bias(target.num_layers() - 1).setConstant(c.q_bias);
    TransitionColumns batch = RandomBatch(dims, 16, rng);
    batch.r.setConstant(c.reward);
    EXPECT_EQ(ddpg.Update(batch, 1).target_mean, c.expected)
        << engine::ChoiceName(c.mode, kTargetClipNames) << " bias " << c.q_bias;
  }
  DdpgConfig config = SmallConfig();
  config.target_clip = TargetClip::kNone;
  engine::Rng rng(1, "ddpg_clip_test");
  Ddpg ddpg(config, dims, rng);
  ddpg.target_critic().bias(ddpg.target_critic().num_layers() - 1).setConstant(1000.0f);
  EXPECT_GT(ddpg.Update(RandomBatch(dims, 16, rng), 1).target_mean, 900.0);  // ≈ 0.98·1000 − ½
}

// A two-state chain, s → 1 − s whatever the action, r(0) = −1, r(1) = 0, γ = 0.9, no done
// flag: Q(0) = −1/(1 − γ²) = −5.263, Q(1) = γ·Q(0) = −4.737 for every action. Trained with the
// reference's structure (updates, then a Polyak target step), the critic must reach both values
// to 0.05 (this build: ≈ 0.01) — wrong γ, a sign error, a done flag or a broken target network
// would miss by ≥ 0.5.
TEST(DdpgTest, CriticLearnsTheFixedPointOfATinyKnownMdp) {
  const DdpgDims dims{2, 0, 1, 1};
  DdpgConfig config = SmallConfig();
  config.gamma = 0.9;
  config.polyak = 0.8;  // targets move faster than the reference's 0.95, to keep the test short
  engine::Rng rng(2, "ddpg_mdp_test");
  Ddpg ddpg(config, dims, rng);
  const int n = 64;
  TransitionColumns batch;
  batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, n);
  batch.g.setZero();
  for (int j = 0; j < n; ++j) {
    const int s = j % 2;
    batch.o.col(j) << (s == 0 ? 1.0f : 0.0f), (s == 1 ? 1.0f : 0.0f);
    batch.o2.col(j) << (s == 1 ? 1.0f : 0.0f), (s == 0 ? 1.0f : 0.0f);
    batch.r(0, j) = s == 0 ? -1.0f : 0.0f;
  }
  ddpg.UpdateNormalizers(batch.o, batch.g);
  for (int cycle = 0; cycle < 300; ++cycle) {
    for (int k = 0; k < 5; ++k) {
      FillUniform(batch.u, rng);
      ddpg.Update(batch, 1);
    }
    ddpg.UpdateTargets();
  }
  FillUniform(batch.u, rng);
  const Eigen::MatrixXf q = ddpg.EvaluateQ(batch);
  const double q_star_0 = -1.0 / (1.0 - 0.81);
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(q(0, j), j % 2 == 0 ? q_star_0 : 0.9 * q_star_0, 0.05) << "column " << j;
  }
}

// A bandit (γ = 0, no clip): r = −Σ_d (u_d − ½)², A = 2. The actor minimises
// −Q(π) + action_l2·mean_d π_d², whose optimum is π_d = ½ / (1 + action_l2/A) = 1/3 for
// action_l2 = 1 (½ without the penalty, ¼ if the mean ignored the action dims, ±1 with a sign
// error): this pins ∂Q/∂u through the critic's input, the tanh output layer and the l2 term.
// Observations and goals are constant and exploration covers u ∈ [0.1, 0.55]², so the critic fits
// Q(u) closely where the actor looks (the actor otherwise settles on the critic's local errors).
// Tolerance 0.05; this build lands within ≈ 0.015.
TEST(DdpgTest, ActorReachesTheL2RegularisedOptimumOfABandit) {
  const DdpgDims dims{3, 0, 2, 2};
  DdpgConfig config = SmallConfig();
  config.gamma = 0.0;
  config.target_clip = TargetClip::kNone;
  engine::Rng rng(3, "ddpg_bandit_test");
  Ddpg ddpg(config, dims, rng);
  TransitionColumns batch = RandomBatch(dims, 256, rng);
  batch.o.setConstant(0.3f);
  batch.o2.setConstant(0.3f);
  batch.g.setConstant(-0.2f);
  for (int step = 0; step < 1500; ++step) {
    FillUniform(batch.u, rng, 0.1, 0.55);
    batch.r = -(batch.u.array() - 0.5f).square().colwise().sum();
    ddpg.Update(batch, 1);
  }
  float action[2];
  ddpg.Act(batch.o.col(0).data(), nullptr, batch.g.col(0).data(), action);
  EXPECT_NEAR(action[0], 1.0 / 3.0, 0.05);
  EXPECT_NEAR(action[1], 1.0 / 3.0, 0.05);
}

// Worker chunks are summed, not averaged (MpiAdam, scale_grad_by_procs=False). After one step
// Adam's first moment is m = (1 − β1)·g, so the two-worker update's m must equal the sum of the
// single-worker m's of its two chunks, and be twice the m of one worker on the whole batch.
TEST(DdpgTest, WorkerChunkGradientsAreSummed) {
  const DdpgDims dims{6, 2, 3, 2};
  engine::Rng data(4, "ddpg_workers_data");
  const TransitionColumns both = RandomBatch(dims, 64, data);
  auto chunk = [&](int begin) {
    TransitionColumns b;
    b.o = both.o.middleCols(begin, 32);
    b.o2 = both.o2.middleCols(begin, 32);
    b.g = both.g.middleCols(begin, 32);
    b.descriptor = both.descriptor.middleCols(begin, 32);
    b.u = both.u.middleCols(begin, 32);
    b.r = both.r.middleCols(begin, 32);
    return b;
  };
  auto make = [&] {
    engine::Rng rng(5, "ddpg_workers_init");
    return Ddpg(SmallConfig(), dims, rng);
  };
  Ddpg two = make(), first = make(), second = make(), one = make();
  two.Update(both, 2);
  first.Update(chunk(0), 1);
  second.Update(chunk(32), 1);
  one.Update(both, 1);
  for (bool critic : {true, false}) {
    const auto& m2 = critic ? two.critic_adam().m() : two.actor_adam().m();
    const Eigen::VectorXf sum =
        critic ? Eigen::VectorXf(first.critic_adam().m() + second.critic_adam().m())
               : Eigen::VectorXf(first.actor_adam().m() + second.actor_adam().m());
    const auto& m1 = critic ? one.critic_adam().m() : one.actor_adam().m();
    const float scale = sum.cwiseAbs().maxCoeff();
    EXPECT_GT(scale, 0.0f);
    EXPECT_LT((m2 - sum).cwiseAbs().maxCoeff(), 1e-5f * scale) << (critic ? "critic" : "actor");
    EXPECT_LT((m2 - 2.0f * m1).cwiseAbs().maxCoeff(), 1e-5f * scale)
        << (critic ? "critic" : "actor");
  }
}

TEST(DdpgTest, UpdateReducesTheCriticLossOnAFixedBatch) {
  const DdpgDims dims{6, 2, 3, 2};
  engine::Rng rng(6, "ddpg_loss_test");
  Ddpg ddpg(SmallConfig(), dims, rng);
  const TransitionColumns batch = RandomBatch(dims, 128, rng);
  // Without target updates the targets are fixed: the critic step is plain regression.
  const double first = ddpg.Update(batch, 2).critic_loss;
  double last = first;
  for (int i = 0; i < 200; ++i) last = ddpg.Update(batch, 2).critic_loss;
  EXPECT_GT(first, 0.1);
  EXPECT_LT(last, 0.05 * first);
}

TEST(DdpgTest, ActIsDeterministicBoundedAndFollowsTheNormalizeSwitch) {
  const DdpgDims dims{4, 2, 3, 2};
  for (bool normalize : {true, false}) {
    DdpgConfig config = SmallConfig();
    config.normalize = normalize;
    config.max_u = 2.0;
    engine::Rng rng(7, "ddpg_act_test");
    Ddpg ddpg(config, dims, rng);
    const float obs[4] = {0.5f, -1.0f, 300.0f, 2.0f}, descriptor[2] = {1, 0}, goal[3] = {1, 2, 3};
    float a[2], b[2];
    ddpg.Act(obs, descriptor, goal, a);
    ddpg.Act(obs, descriptor, goal, b);
    EXPECT_EQ(std::memcmp(a, b, sizeof(a)), 0);
    EXPECT_LE(std::abs(a[0]), 2.0f);
    Eigen::MatrixXf o(4, 50), g(3, 50);
    FillUniform(o, rng, 5, 9);
    FillUniform(g, rng, 5, 9);
    ddpg.UpdateNormalizers(o, g);
    ddpg.Act(obs, descriptor, goal, b);
    // Statistics are kept either way, but only the normalising learner sees them.
    EXPECT_EQ(std::memcmp(a, b, sizeof(a)) != 0, normalize);
    EXPECT_GT(ddpg.obs_normalizer().mean()[0], 5.0f);
  }
}

TEST(DdpgTest, ValidateNamesTheBadKey) {
  DdpgConfig config;
  config.gamma = 1.0;
  try {
    config.Validate();
    FAIL() << "gamma = 1 accepted";
  } catch (const engine::ConfigError& e) {
    EXPECT_EQ(e.key(), "gamma");
  }
}

Eigen::VectorXf TrainedParams(uint64_t seed) {
  const DdpgDims dims{6, 2, 3, 2};
  engine::Rng rng(seed, "ddpg_determinism");
  Ddpg ddpg(SmallConfig(), dims, rng);
  TransitionColumns batch = RandomBatch(dims, 64, rng);
  ddpg.UpdateNormalizers(batch.o, batch.g);
  for (int i = 0; i < 5; ++i) ddpg.Update(batch, 2);
  ddpg.UpdateTargets();
  Eigen::VectorXf all(ddpg.actor().num_params() + ddpg.target_critic().num_params());
  all << ddpg.actor().params(), ddpg.target_critic().params();
  return all;
}

// Chunks on several threads, each with its own copy of the networks, summed in worker order:
// parameters, Adam moments and the reported losses carry the same bits at any thread count
// (also more threads than chunks, and chunks not a multiple of the threads).
TEST(DdpgTest, UpdateBitsDoNotDependOnTheThreadCount) {
#if !IM3HRL_HAVE_OPENMP
  GTEST_SKIP() << "this build has no OpenMP: updates run on one thread";
#endif
  const DdpgDims dims{6, 2, 3, 2};
  auto train = [&](int threads, std::vector<double>* losses) {
    engine::Rng init(6, "ddpg_threads_init"), data(7, "ddpg_threads_data");
    Ddpg ddpg(SmallConfig(), dims, init);
    ddpg.set_threads(threads);
    for (int step = 0; step < 4; ++step) {
      const DdpgUpdateStats stats = ddpg.Update(RandomBatch(dims, 5 * 24, data), 5);
      losses->insert(losses->end(),
                     {stats.critic_loss, stats.actor_loss, stats.q_mean, stats.target_mean});
      if (step % 2 == 1) ddpg.UpdateTargets();
    }
    Eigen::VectorXf all(ddpg.actor().num_params() + ddpg.critic().num_params() +
                        ddpg.critic_adam().m().size());
    all << ddpg.actor().params(), ddpg.critic().params(), ddpg.critic_adam().m();
    return all;
  };
  std::vector<double> losses_1;
  const Eigen::VectorXf one = train(1, &losses_1);
  for (int threads : {2, 3, 8}) {
    std::vector<double> losses;
    const Eigen::VectorXf many = train(threads, &losses);
    EXPECT_EQ(std::memcmp(one.data(), many.data(), sizeof(float) * one.size()), 0) << threads;
    EXPECT_EQ(losses, losses_1) << threads;
  }
}

// Model rollouts act in batches between BeginBatchActing and EndBatchActing, their columns
// spread over the threads: every action carries the bits of one thread, on every backend and
// precision, for the actor and its target, for batches of whole 16-column groups and not, and
// for a smaller batch after a larger one. The main network forwarding fewer columns than the
// batch shows that the columns were indeed split (from two column groups on: 16 columns on
// eigen, 256 on onednn).
TEST(DdpgTest, BatchActingBitsDoNotDependOnTheThreadCount) {
#if !IM3HRL_HAVE_OPENMP
  GTEST_SKIP() << "this build has no OpenMP: batches run on one thread";
#endif
  const DdpgDims dims{10, 3, 6, 4};
  using nn::GemmBackend;
  using nn::Precision;
  std::vector<nn::NnSpec> specs = {{GemmBackend::kEigen, Precision::kFp32}};
  if (nn::OneDnnAvailable()) {
    specs.insert(specs.end(), {{GemmBackend::kOneDnn, Precision::kFp32},
                               {GemmBackend::kOneDnn, Precision::kBf16}});
  }
  for (const nn::NnSpec& spec : specs) {
    for (const bool target : {false, true}) {
      const int unit = nn::IndependentColumnBlock(spec.Resolve().backend);
      for (const int n : {7, 40, 256, 411, 700}) {
        auto act = [&](int threads, int* main_batch) {
          DdpgConfig config = SmallConfig();
          config.nn = spec;
          engine::Rng init(11, "ddpg_act_init"), data(12, "ddpg_act_data");
          Ddpg ddpg(config, dims, init);
          ddpg.set_threads(threads);
          ddpg.Update(RandomBatch(dims, 64, data), 2);  // the actor and its target now differ
          Eigen::MatrixXf o(dims.obs, n), d = Eigen::MatrixXf::Zero(dims.descriptor, n),
                                          g(dims.goal, n), actions(dims.action, n + n / 2 + 1);
          FillUniform(o, data, -3, 3);
          FillUniform(g, data, -3, 3);
          for (int j = 0; j < n; ++j) d(j % dims.descriptor, j) = 1;
          ddpg.UpdateNormalizers(o, g);
          ddpg.BeginBatchActing(target);
          ddpg.ActBatch(o, d, g, target, actions.leftCols(n));
          *main_batch = (target ? ddpg.target_actor() : ddpg.actor()).batch();
          const int m = n / 2 + 1;
          ddpg.ActBatch(o.rightCols(m), d.rightCols(m), g.rightCols(m), target,
                        actions.rightCols(m));
          ddpg.EndBatchActing();
          return actions;
        };
        int batch_1 = 0;
        const Eigen::MatrixXf one = act(1, &batch_1);
        EXPECT_EQ(batch_1, n);
        for (const int threads : {2, 3}) {
          int batch_k = 0;
          const Eigen::MatrixXf many = act(threads, &batch_k);
          const std::string what = std::string(nn::BackendName(spec.backend)) + " " +
                                   nn::PrecisionName(spec.precision) +
                                   (target ? " target" : " actor") + ", " + std::to_string(n) +
                                   " columns, " + std::to_string(threads) + " threads";
          EXPECT_EQ(std::memcmp(one.data(), many.data(), sizeof(float) * one.size()), 0) << what;
          if (n >= 2 * unit) {
            EXPECT_LT(batch_k, n) << what;
          }
        }
      }
    }
  }
}

// ActBatchOn with a frozen copy of the (target) actor and a buffer of the caller's: ActBatch's
// bits, for the actor and its target (FGRS's lanes act this way on their own threads).
TEST(DdpgTest, ActBatchOnAFrozenCopyGivesActBatchsBits) {
  const DdpgDims dims{10, 3, 6, 4};
  engine::Rng init(13, "ddpg_on_init"), data(14, "ddpg_on_data");
  Ddpg ddpg(SmallConfig(), dims, init);
  ddpg.Update(RandomBatch(dims, 64, data), 2);  // the actor and its target now differ
  const int n = 300;
  Eigen::MatrixXf o(dims.obs, n), d = Eigen::MatrixXf::Zero(dims.descriptor, n), g(dims.goal, n);
  FillUniform(o, data, -3, 3);
  FillUniform(g, data, -3, 3);
  for (int j = 0; j < n; ++j) d(j % dims.descriptor, j) = 1;
  ddpg.UpdateNormalizers(o, g);
  for (const bool target : {false, true}) {
    Eigen::MatrixXf want(dims.action, n), got(dims.action, n), buffer;
    ddpg.BeginBatchActing(target);
    ddpg.ActBatch(o, d, g, target, want);
    ddpg.EndBatchActing();
    nn::Mlp copy = target ? ddpg.target_actor() : ddpg.actor();
    copy.FreezeWeights();
    ddpg.ActBatchOn(copy, buffer, o, d, g, got);
    copy.ThawWeights();
    EXPECT_EQ(std::memcmp(want.data(), got.data(), sizeof(float) * want.size()), 0) << target;
  }
}

// The goal-slot mask (the paper's frozen weights of unselected goals): with goal normalisation
// on, a batch pursuing module 0 only gives the first-layer weights of slot 1's goal inputs
// exactly zero gradient, actor and critic; without the mask the normalised zeros (−μ/σ) give
// them gradient. Acting masks too: module 0's action ignores what slot 1 holds.
TEST(DdpgTest, TheGoalMaskGivesUnselectedSlotsZeroFirstLayerGradient) {
  const DdpgDims dims{5, 2, 4, 2};  // goal slots [0, 2) and [2, 4)
  const int n = 64, g0 = dims.obs + dims.descriptor;
  engine::Rng data(15, "mask_data");
  replay::TransitionColumns mixed = RandomBatch(dims, n, data);
  for (int j = 0; j < n; ++j) {  // modular goals: zeros outside the column's own slot
    const int m = j % 2;
    mixed.descriptor.col(j).setZero();
    mixed.descriptor(m, j) = 1;
    mixed.g.block(2 * (1 - m), j, 2, 1).setZero();
  }
  replay::TransitionColumns module0 = mixed;
  for (int j = 0; j < n; ++j) {
    module0.descriptor.col(j) << 1, 0;
    module0.g.block(2, j, 2, 1).setZero();
    module0.g.block(0, j, 2, 1) = mixed.g.block(0, j - j % 2, 2, 1);
  }
  for (const bool mask : {false, true}) {
    engine::Rng init(16, "mask_init");
    Ddpg ddpg(SmallConfig(), dims, init);
    ddpg.UpdateNormalizers(mixed.o, mixed.g);  // slot 1's mean is not 0
    if (mask) ddpg.set_goal_mask({{0, 2}, {2, 4}});
    ddpg.Update(module0, 1);
    for (nn::Mlp* net : {&ddpg.actor(), &ddpg.critic()}) {
      const Eigen::MatrixXf w = net->weight_grad(0);
      const float slot1 = w.middleCols(g0 + 2, 2).cwiseAbs().maxCoeff();
      const float slot0 = w.middleCols(g0, 2).cwiseAbs().maxCoeff();
      EXPECT_GT(slot0, 0.0f);
      if (mask) {
        EXPECT_EQ(slot1, 0.0f);
      } else {
        EXPECT_GT(slot1, 0.0f);
      }
    }
    if (!mask) continue;
    const float obs[5] = {0.1f, -0.2f, 0.3f, 0.0f, 0.5f}, d[2] = {1, 0};
    const float a_goal[4] = {0.2f, 0.1f, 0.0f, 0.0f}, b_goal[4] = {0.2f, 0.1f, 3.0f, -4.0f};
    float a[2], b[2];
    ddpg.Act(obs, d, a_goal, a);
    ddpg.Act(obs, d, b_goal, b);
    EXPECT_EQ(a[0], b[0]);
    EXPECT_EQ(a[1], b[1]);
  }
}

TEST(DdpgTest, UpdatesAreBitIdenticalForASeedAndDifferAcrossSeeds) {
  const Eigen::VectorXf a = TrainedParams(8), b = TrainedParams(8), c = TrainedParams(9);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * a.size()), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), sizeof(float) * a.size()), 0);
}

}  // namespace
}  // namespace im3hrl::algorithms::learners
