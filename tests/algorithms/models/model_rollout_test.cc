// Tests for algorithms/models/model_rollout.h: with a model double that replays stored episodes
// (state_k → state_{k+1} by exact lookup) a rollout of k steps from state_t ends exactly at
// state_{t+k}; the active set shrinks; the disagreement stop, clipping and the uniform goal step
// do what the header says; with the real GaussianEnsemble, batched rollouts match rollouts of one
// column at a time; and the same rng stream gives the same bits.
#include "algorithms/models/model_rollout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <utility>

#include "algorithms/models/gaussian_ensemble.h"
#include "engine/core/check.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::models {
namespace {

constexpr int kStateDim = 4;
constexpr int kActionDim = 2;

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng, double lo = -1, double hi = 1) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(lo, hi));
  return m;
}

bool SameBits(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

// Replays stored episodes: the next state of a stored state is the one stored after it, found
// by exact lookup (any other state fails the test). The policy below writes [s(0); member] as the
// action, so the model also checks that states, actions and members stayed aligned. Its
// disagreement is a table per episode step, set by the test.
class ReplayModel : public DynamicsModel {
 public:
  ReplayModel(std::vector<Eigen::MatrixXf> episodes, int members)
      : episodes_(std::move(episodes)), members_(members) {
    for (const Eigen::MatrixXf& e : episodes_) disagreement_.emplace_back(e.cols(), 0.0f);
  }
  int members() const override { return members_; }
  int state_dim() const override { return kStateDim; }
  int action_dim() const override { return kActionDim; }

  void PredictNextState(const std::vector<int>& member_of_column, const nn::ConstMatrixRef& state,
                        const nn::ConstMatrixRef& action, PredictMode, engine::Rng*,
                        nn::MatrixRef next_state) override {
    predict_columns.push_back(static_cast<int>(state.cols()));
    EXPECT_EQ(member_of_column.size(), static_cast<size_t>(state.cols()));
    for (Eigen::Index j = 0; j < state.cols(); ++j) {
      const auto [e, k] = Find(state.col(j));
      EXPECT_EQ(action(0, j), state(0, j)) << "action not aligned with its state";
      EXPECT_EQ(action(1, j), static_cast<float>(member_of_column[j])) << "member not aligned";
      if (e < 0 || k + 1 >= episodes_[e].cols()) {
        ADD_FAILURE() << "state has no stored successor";
        next_state.col(j).setConstant(std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      next_state.col(j) = episodes_[e].col(k + 1);
    }
  }
  void MemberDisagreement(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef&,
                          nn::MatrixRef out) override {
    for (Eigen::Index j = 0; j < state.cols(); ++j) {
      const auto [e, k] = Find(state.col(j));
      ASSERT_GE(e, 0) << "disagreement asked for an unknown state";
      out(0, j) = disagreement_[e][k];
    }
  }

  std::pair<int, int> Find(const Eigen::Ref<const Eigen::VectorXf>& s) const {
    for (int e = 0; e < static_cast<int>(episodes_.size()); ++e) {
      for (int k = 0; k < episodes_[e].cols(); ++k) {
        if (episodes_[e].col(k) == s) return {e, k};
      }
    }
    return {-1, -1};
  }
  const Eigen::MatrixXf& episode(int e) const { return episodes_[e]; }
  std::vector<float>& disagreement(int e) { return disagreement_[e]; }

  std::vector<int> predict_columns;  // per PredictNextState call: its column count

 private:
  std::vector<Eigen::MatrixXf> episodes_;
  std::vector<std::vector<float>> disagreement_;
  int members_;
};

// Acts [s(0); member of the column]; records each call's column count and checks that column j,
// on its k-th call, is shown expected(j, k) when an expectation is given.
class RecordingPolicy : public RolloutPolicy {
 public:
  explicit RecordingPolicy(std::vector<int> member_of_column)
      : member_(std::move(member_of_column)), visits_(member_.size(), 0) {}
  void Act(const std::vector<int>& active_columns, const nn::ConstMatrixRef& states,
           nn::MatrixRef actions) override {
    ASSERT_EQ(active_columns.size(), static_cast<size_t>(states.cols()));
    ASSERT_EQ(actions.cols(), states.cols());
    call_columns.push_back(static_cast<int>(states.cols()));
    for (Eigen::Index c = 0; c < states.cols(); ++c) {
      const int j = active_columns[c];
      if (expected) {
        EXPECT_EQ(states.col(c), expected(j, visits_[j])) << "column " << j;
      }
      ++visits_[j];
      actions(0, c) = states(0, c);
      actions(1, c) = static_cast<float>(member_[j]);
    }
  }
  int total_columns() const { return std::accumulate(call_columns.begin(), call_columns.end(), 0); }

  std::vector<int> call_columns;
  std::function<Eigen::VectorXf(int column, int step)> expected;

 private:
  std::vector<int> member_;
  std::vector<int> visits_;
};

// Three stored episodes of 31 states (t = 0..30), distinct random values.
std::vector<Eigen::MatrixXf> Episodes(engine::Rng& rng) {
  return {Uniform(kStateDim, 31, rng), Uniform(kStateDim, 31, rng), Uniform(kStateDim, 31, rng)};
}

// A batch of columns: column j starts at episode[j] step t[j] and rolls h[j] steps.
struct Batch {
  std::vector<int> episode, t, h, member;
  Eigen::MatrixXf start;
};

Batch MakeBatch(const ReplayModel& model, const std::vector<int>& horizons, int members,
                engine::Rng& rng) {
  Batch b;
  const int n = static_cast<int>(horizons.size());
  b.start.resize(kStateDim, n);
  for (int j = 0; j < n; ++j) {
    b.episode.push_back(j % 3);
    b.h.push_back(horizons[j]);
    b.t.push_back(static_cast<int>(rng.UniformInt(31 - horizons[j])));  // t + h ≤ 30
    b.member.push_back(static_cast<int>(rng.UniformInt(members)));
    b.start.col(j) = model.episode(b.episode[j]).col(b.t[j]);
  }
  return b;
}

RolloutOptions MeanOptions() {
  RolloutOptions options;
  options.mode = PredictMode::kMean;
  return options;
}

TEST(ModelRolloutTest, MixedHorizonsEndExactlyAtTheStoredFutureStateAndTheActiveSetShrinks) {
  engine::Rng rng(1, "rollout_replay_test");
  ReplayModel model(Episodes(rng), 5);
  // 0 and the maximum 30 (which must start at t = 0), 1, and a spread of the rest.
  std::vector<int> horizons = {0, 30, 1, 0, 30, 29, 2};
  for (int j = 0; j < 33; ++j) horizons.push_back(static_cast<int>(rng.UniformInt(31)));
  Batch b = MakeBatch(model, horizons, 5, rng);
  RecordingPolicy policy(b.member);
  policy.expected = [&](int j, int step) -> Eigen::VectorXf {
    return model.episode(b.episode[j]).col(b.t[j] + step);
  };
  ModelRollout rollout(model);
  Eigen::MatrixXf end(kStateDim, b.start.cols());
  std::vector<int> steps;
  rollout.Run(b.start, b.h, b.member, policy, MeanOptions(), nullptr, end, &steps);

  for (int j = 0; j < static_cast<int>(horizons.size()); ++j) {
    EXPECT_EQ(steps[j], b.h[j]) << "column " << j;
    EXPECT_EQ(end.col(j), model.episode(b.episode[j]).col(b.t[j] + b.h[j]))
        << "column " << j << " from t = " << b.t[j] << ", h = " << b.h[j];
  }
  // Step t acts on exactly the columns with h > t: 30 calls, Σ active = Σ h.
  ASSERT_EQ(policy.call_columns.size(), 30u);
  for (int t = 0; t < 30; ++t) {
    int longer = 0;
    for (int h : b.h) longer += h > t ? 1 : 0;
    EXPECT_EQ(policy.call_columns[t], longer) << "step " << t;
  }
  EXPECT_EQ(policy.total_columns(), std::accumulate(b.h.begin(), b.h.end(), 0));
  EXPECT_EQ(model.predict_columns, policy.call_columns);  // one prediction per policy call

  // In place (end_state = start_state), as a relabelling buffer would use it: the same result.
  RecordingPolicy again(b.member);
  Eigen::MatrixXf in_place = b.start;
  rollout.Run(in_place, b.h, b.member, again, MeanOptions(), nullptr, in_place, &steps);
  EXPECT_EQ(in_place, end);
}

TEST(ModelRolloutTest, ZeroHorizonsReturnTheStartStatesWithoutCallingAnything) {
  engine::Rng rng(2, "rollout_zero_test");
  ReplayModel model(Episodes(rng), 2);
  Batch b = MakeBatch(model, {0, 0, 0}, 2, rng);
  RecordingPolicy policy(b.member);
  ModelRollout rollout(model);
  Eigen::MatrixXf end = Eigen::MatrixXf::Constant(kStateDim, 3, 7.0f);
  std::vector<int> steps = {9, 9, 9, 9, 9};
  rollout.Run(b.start, b.h, b.member, policy, MeanOptions(), nullptr, end, &steps);
  EXPECT_EQ(end, b.start);
  EXPECT_EQ(steps, std::vector<int>(3, 0));
  EXPECT_TRUE(policy.call_columns.empty());
  EXPECT_TRUE(model.predict_columns.empty());
}

// Disagreement 0.25·k at step k of episodes 0 and 2 (exact in float), threshold 2.5: a rollout
// may act at k ≤ 10 (2.5 does not exceed 2.5) and stops at the first step it would start from
// k = 11, keeping that state. Episode 1 is 0 except a NaN at k = 5, which stops too.
TEST(ModelRolloutTest, DisagreementStopsAtTheStepWhereTheThresholdIsCrossed) {
  engine::Rng rng(3, "rollout_disagreement_test");
  ReplayModel model(Episodes(rng), 3);
  for (int e : {0, 2}) {
    for (int k = 0; k <= 30; ++k) model.disagreement(e)[k] = 0.25f * k;
  }
  model.disagreement(1)[5] = std::numeric_limits<float>::quiet_NaN();
  std::vector<int> horizons;
  for (int j = 0; j < 60; ++j) horizons.push_back(static_cast<int>(rng.UniformInt(31)));
  Batch b = MakeBatch(model, horizons, 3, rng);
  // Pinned (t, h), episode j % 3: in episode 0 from k = 10 one step is allowed; in episode 1 from
  // k = 2 the NaN at k = 5 stops after 3 steps; in episode 2 from k = 11 no step is taken; in
  // episode 0 from k = 0 with h = 30 the stop comes after 11 steps.
  const std::vector<std::pair<int, int>> pinned = {{10, 1}, {2, 9}, {11, 5}, {0, 30}};
  for (int j = 0; j < 4; ++j) {
    b.t[j] = pinned[j].first;
    b.h[j] = pinned[j].second;
    b.start.col(j) = model.episode(b.episode[j]).col(b.t[j]);
  }
  RecordingPolicy policy(b.member);
  RolloutOptions options = MeanOptions();
  options.disagreement_threshold = 2.5;
  ModelRollout rollout(model);
  Eigen::MatrixXf end(kStateDim, 60);
  std::vector<int> steps;
  rollout.Run(b.start, b.h, b.member, policy, options, nullptr, end, &steps);

  const std::vector<int> pinned_steps = {1, 3, 0, 11};
  int stopped = 0, total_steps = 0;
  for (int j = 0; j < 60; ++j) {
    int expected = b.h[j];  // the first step s < h whose start state is not trusted, else h
    for (int s = 0; s < b.h[j]; ++s) {
      if (!(model.disagreement(b.episode[j])[b.t[j] + s] <= 2.5f)) {
        expected = s;
        ++stopped;
        break;
      }
    }
    if (j < 4) {
      EXPECT_EQ(expected, pinned_steps[j]) << "the test's own pinned case " << j;
    }
    EXPECT_EQ(steps[j], expected) << "column " << j << " from t = " << b.t[j] << ", h = " << b.h[j];
    EXPECT_EQ(end.col(j), model.episode(b.episode[j]).col(b.t[j] + expected)) << "column " << j;
    total_steps += expected;
  }
  EXPECT_GT(stopped, 10);  // the batch exercises the stop, not only the horizons
  // A stopped column was shown to the policy at the step it stopped, but not predicted.
  EXPECT_EQ(policy.total_columns(), total_steps + stopped);
  EXPECT_EQ(std::accumulate(model.predict_columns.begin(), model.predict_columns.end(), 0),
            total_steps);
}

// next = s + v per dim, which drives states out of range; after every step the state is clipped.
class DriftModel : public DynamicsModel {
 public:
  int members() const override { return 2; }
  int state_dim() const override { return kStateDim; }
  int action_dim() const override { return kActionDim; }
  void PredictNextState(const std::vector<int>&, const nn::ConstMatrixRef& state,
                        const nn::ConstMatrixRef&, PredictMode, engine::Rng*,
                        nn::MatrixRef next_state) override {
    next_state = state.colwise() + drift;
  }
  void MemberDisagreement(const nn::ConstMatrixRef&, const nn::ConstMatrixRef&,
                          nn::MatrixRef out) override {
    out.setZero();
  }
  Eigen::Vector4f drift{0.5f, -0.5f, 0.1f, 0.0f};
};

class ZeroPolicy : public RolloutPolicy {
 public:
  void Act(const std::vector<int>&, const nn::ConstMatrixRef&, nn::MatrixRef actions) override {
    actions.setZero();
  }
};

TEST(ModelRolloutTest, ImaginedStatesAreClippedAfterEveryStepAndRealStartsAreNot) {
  engine::Rng rng(4, "rollout_clip_test");
  DriftModel model;
  const int n = 20;
  Eigen::MatrixXf start = Uniform(kStateDim, n, rng, -0.9, 0.9);
  start(0, 0) = 5.0f;  // out of range, h = 0: returned as given
  std::vector<int> h(n), member(n, 1);
  for (int j = 1; j < n; ++j) h[j] = static_cast<int>(rng.UniformInt(8)) + 1;
  h[1] = 1;
  RolloutOptions options = MeanOptions();
  options.clip_low = Eigen::Vector4f(-1, -1, -1, -1);
  options.clip_high = Eigen::Vector4f(1, 1, 0.25f, 1);
  ZeroPolicy policy;
  ModelRollout rollout(model);
  Eigen::MatrixXf end(kStateDim, n);
  std::vector<int> steps;
  rollout.Run(start, h, member, policy, options, nullptr, end, &steps);

  EXPECT_EQ(end.col(0), start.col(0));
  int clipped = 0;
  for (int j = 1; j < n; ++j) {
    Eigen::Vector4f s = start.col(j);
    for (int k = 0; k < h[j]; ++k) {
      const Eigen::Vector4f free = s + model.drift;
      s = free.cwiseMax(options.clip_low).cwiseMin(options.clip_high);
      clipped += (free != s) ? 1 : 0;
    }
    EXPECT_EQ(Eigen::Vector4f(end.col(j)), s) << "column " << j;
    EXPECT_TRUE((end.col(j).array() >= options.clip_low.array()).all() &&
                (end.col(j).array() <= options.clip_high.array()).all());
  }
  EXPECT_GT(clipped, n);  // the drift does leave the range, so the clip is exercised
}

// kUniform draws k_j = UniformInt(h_j + 1) per column, in column order, before any step, and
// returns the state after k_j steps, running only those. In kMean nothing else is drawn.
TEST(ModelRolloutTest, UniformGoalStepReturnsTheStateAtADrawnStepInRange) {
  engine::Rng rng(5, "rollout_uniform_test");
  ReplayModel model(Episodes(rng), 4);
  std::vector<int> horizons;
  for (int j = 0; j < 300; ++j) horizons.push_back(j % 7);  // 0..6
  Batch b = MakeBatch(model, horizons, 4, rng);
  RecordingPolicy policy(b.member);
  RolloutOptions options = MeanOptions();
  options.goal_step = GoalStep::kUniform;
  engine::Rng draws(6, "rollout_uniform_draws");
  engine::Rng replay = draws;
  ModelRollout rollout(model);
  Eigen::MatrixXf end(kStateDim, 300);
  std::vector<int> steps;
  rollout.Run(b.start, b.h, b.member, policy, options, &draws, end, &steps);

  std::vector<int> seen(7, 0);
  int total = 0;
  for (int j = 0; j < 300; ++j) {
    const int k = static_cast<int>(replay.UniformInt(b.h[j] + 1));
    EXPECT_EQ(steps[j], k) << "column " << j;
    EXPECT_LE(steps[j], b.h[j]);
    EXPECT_EQ(end.col(j), model.episode(b.episode[j]).col(b.t[j] + k)) << "column " << j;
    if (b.h[j] == 6) ++seen[k];
    total += k;
  }
  for (int k = 0; k <= 6; ++k) EXPECT_GT(seen[k], 0) << "goal step " << k << " never drawn";
  EXPECT_EQ(policy.total_columns(), total);  // steps beyond the goal step are not run
  EXPECT_EQ(draws.NextU64(), replay.NextU64());
}

TEST(ModelRolloutTest, OptionsValidateThresholdAndClipRange) {
  RolloutOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.disagreement_threshold = -0.1;
  EXPECT_THROW(options.Validate(), engine::ConfigError);
  options.disagreement_threshold = 0.5;
  options.clip_low = Eigen::VectorXf::Zero(2);
  EXPECT_THROW(options.Validate(), engine::ConfigError);  // no clip_high
  options.clip_high = Eigen::VectorXf::Zero(2);
  options.clip_high[0] = 1;
  options.clip_high[1] = -1;
  EXPECT_THROW(options.Validate(), engine::ConfigError);  // low > high in dim 1
  options.clip_high[1] = 0;
  EXPECT_NO_THROW(options.Validate());
}

// A column-independent deterministic policy: a = tanh(W·s), one column at a time, so its bits
// do not depend on the batch.
class TanhPolicy : public RolloutPolicy {
 public:
  TanhPolicy(int action_dim, int state_dim, engine::Rng& rng)
      : weight_(Uniform(action_dim, state_dim, rng)) {}
  void Act(const std::vector<int>&, const nn::ConstMatrixRef& states,
           nn::MatrixRef actions) override {
    for (Eigen::Index c = 0; c < states.cols(); ++c) {
      for (Eigen::Index i = 0; i < weight_.rows(); ++i) {
        float sum = 0;
        for (Eigen::Index k = 0; k < weight_.cols(); ++k) sum += weight_(i, k) * states(k, c);
        actions(i, c) = std::tanh(sum);
      }
    }
  }

 private:
  Eigen::MatrixXf weight_;
};

struct EnsembleSetup {
  static constexpr int kS = 10, kA = 3;
  engine::Rng rng{7, "rollout_ensemble_test"};
  GaussianEnsemble ensemble{GaussianEnsembleConfig{}, kS, kA, rng};  // 5 × (4 × 200 swish)
  TanhPolicy policy{kA, kS, rng};
  EnsembleSetup() {
    ensemble.FitInputScaler(Uniform(kS, 500, rng), Uniform(kA, 500, rng));
    // Larger output weights than the init, so rollouts move and members disagree visibly.
    const int last = ensemble.member(0).num_layers() - 1;
    for (int m = 0; m < ensemble.members(); ++m) ensemble.member(m).weight(last) *= 16.0f;
  }
};

// Batched kMean rollouts equal rollouts of one column at a time to within 1e-6 (relative; 3.3e-7
// measured), not bitwise: a one-column forward pass takes Eigen's GEMV path, a batch its GEMM
// kernel, whose depth blocking and edge kernels depend on the product's shape, so the 200-long
// dot products are summed in different orders (even two batches of different widths differ in
// the last bits). Sums compound over up to 12 steps, hence a tolerance above one ulp.
TEST(ModelRolloutTest, EnsembleBatchedMeanRolloutsMatchOneColumnAtATime) {
  EnsembleSetup setup;
  const int n = 300;  // > 256: GaussianEnsemble's chunks split the active set
  const Eigen::MatrixXf start = Uniform(EnsembleSetup::kS, n, setup.rng);
  std::vector<int> h(n), member(n);
  for (int j = 0; j < n; ++j) {
    h[j] = static_cast<int>(setup.rng.UniformInt(13));
    member[j] = static_cast<int>(setup.rng.UniformInt(5));
  }
  ModelRollout rollout(setup.ensemble);
  Eigen::MatrixXf batched(EnsembleSetup::kS, n);
  std::vector<int> steps;
  rollout.Run(start, h, member, setup.policy, MeanOptions(), nullptr, batched, &steps);
  EXPECT_EQ(steps, h);

  double worst = 0, moved = 0;
  Eigen::MatrixXf one(EnsembleSetup::kS, 1);
  std::vector<int> one_steps;
  for (int j = 0; j < n; ++j) {
    rollout.Run(start.col(j), {h[j]}, {member[j]}, setup.policy, MeanOptions(), nullptr, one,
                &one_steps);
    const double scale = std::max(1.0, static_cast<double>(one.cwiseAbs().maxCoeff()));
    worst = std::max(worst, (batched.col(j) - one.col(0)).cwiseAbs().maxCoeff() / scale);
    moved = std::max(moved, static_cast<double>((one.col(0) - start.col(j)).norm()));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(moved, 0.5);  // the rollouts go somewhere: the comparison is not trivially exact
}

// Sampled predictions, uniform goal steps, the disagreement stop and clipping all on: the same
// rng stream gives the same bits, also from an engine whose workspaces a larger call grew; a
// different stream gives different states.
TEST(ModelRolloutTest, SameRngStreamGivesTheSameBits) {
  EnsembleSetup setup;
  const int n = 400;
  const Eigen::MatrixXf start = Uniform(EnsembleSetup::kS, n, setup.rng);
  std::vector<int> h(n), member(n);
  for (int j = 0; j < n; ++j) {
    h[j] = static_cast<int>(setup.rng.UniformInt(30)) + 1;
    member[j] = static_cast<int>(setup.rng.UniformInt(5));
  }
  RolloutOptions options;  // kSample
  options.goal_step = GoalStep::kUniform;
  options.clip_low = Eigen::VectorXf::Constant(EnsembleSetup::kS, -2.0f);
  options.clip_high = Eigen::VectorXf::Constant(EnsembleSetup::kS, 2.0f);
  Eigen::MatrixXf spread(1, n), actions(EnsembleSetup::kA, n);
  setup.policy.Act({}, start, actions);
  setup.ensemble.MemberDisagreement(start, actions, spread);
  std::vector<float> sorted(spread.data(), spread.data() + n);
  std::sort(sorted.begin(), sorted.end());
  options.disagreement_threshold = sorted[n * 9 / 10];  // stops about a tenth at once, more later

  auto run = [&](ModelRollout& rollout, uint64_t seed, std::vector<int>* steps) {
    engine::Rng rng(seed, "rollout_determinism");
    Eigen::MatrixXf end(EnsembleSetup::kS, n);
    rollout.Run(start, h, member, setup.policy, options, &rng, end, steps);
    return end;
  };
  ModelRollout first(setup.ensemble), second(setup.ensemble);
  {
    const Eigen::MatrixXf big = Uniform(EnsembleSetup::kS, 2 * n, setup.rng);
    std::vector<int> big_h(2 * n, 3), big_member(2 * n, 2), ignored;
    Eigen::MatrixXf big_end(EnsembleSetup::kS, 2 * n);
    engine::Rng rng(99, "rollout_warmup");
    first.Run(big, big_h, big_member, setup.policy, options, &rng, big_end, &ignored);
  }
  std::vector<int> steps_a, steps_b, steps_c;
  const Eigen::MatrixXf a = run(first, 11, &steps_a);
  const Eigen::MatrixXf b = run(second, 11, &steps_b);
  const Eigen::MatrixXf c = run(second, 12, &steps_c);
  EXPECT_TRUE(SameBits(a, b));
  EXPECT_EQ(steps_a, steps_b);
  int stopped_early = 0;
  for (int j = 0; j < n; ++j) stopped_early += steps_a[j] < h[j] ? 1 : 0;
  EXPECT_GT(stopped_early, n / 2);  // the goal-step draw and the stop both shorten rollouts
  EXPECT_FALSE(SameBits(a, c));
}

}  // namespace
}  // namespace im3hrl::algorithms::models
