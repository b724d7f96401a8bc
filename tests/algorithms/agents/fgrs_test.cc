#include "algorithms/agents/fgrs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "algorithms/agents/random_agent.h"
#include "algorithms/replay/module_replay.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"

namespace im3hrl::algorithms::agents {
namespace {

// A model double that knows the stored episodes: the next state of a stored observation is the
// episode's own next observation (found by its exact bits), so an imagined rollout of k steps
// from s_{t+1} replays s_{t+1+k} — and FGRS must then return HER's future goal at t + 1 + k.
// The last observation of an episode maps to itself.
class ReplayingModel final : public models::DynamicsModel {
 public:
  ReplayingModel(const replay::EpisodeStore& store, const std::vector<int>& slots, int obs_dim,
                 int steps)
      : obs_dim_(obs_dim) {
    for (int slot : slots) {
      for (int t = 0; t <= steps; ++t) {
        next_[Key(store.obs(slot, t))] = store.obs(slot, std::min(t + 1, steps));
      }
    }
  }
  int members() const override { return 3; }
  int state_dim() const override { return obs_dim_; }
  int action_dim() const override { return 2; }
  void PredictNextState(const std::vector<int>&, const nn::ConstMatrixRef& state,
                        const nn::ConstMatrixRef&, models::PredictMode, engine::Rng*,
                        nn::MatrixRef next_state) override {
    for (Eigen::Index j = 0; j < state.cols(); ++j) {
      const Eigen::VectorXf s = state.col(j);
      const auto found = next_.find(Key(s.data()));
      ASSERT_NE(found, next_.end()) << "a rollout left the stored trajectories";
      next_state.col(j) = Eigen::Map<const Eigen::VectorXf>(found->second, obs_dim_);
    }
  }
  void MemberDisagreement(const nn::ConstMatrixRef&, const nn::ConstMatrixRef&,
                          nn::MatrixRef out) override {
    out.setZero();
  }

 private:
  std::string Key(const float* s) const {
    return std::string(reinterpret_cast<const char*>(s), sizeof(float) * obs_dim_);
  }
  int obs_dim_;
  std::map<std::string, const float*> next_;
};

class FgrsTest : public ::testing::Test {
 protected:
  FgrsTest()
      : env_(Config()),
        layout_(env_.layout()),
        random_(RandomAgentConfig{}, layout_),
        replay_(env_, replay::ReplayConfig{}, 1, 64) {
    engine::Rng rng(1, "store");
    for (int i = 0; i < 24; ++i) {
      engine::Episode episode;
      engine::RunEpisode(env_, random_, i % 3, engine::ActMode::kExplore, 5, "test", i, i, episode);
      replay_.Store(episode, rng);
    }
    for (int slot : replay_.new_slots()) slots_.push_back(slot);
    learners::DdpgConfig small;
    small.hidden_units = 16;
    engine::Rng init(2, "init");
    ddpg_ =
        std::make_unique<learners::Ddpg>(small,
                                         learners::DdpgDims{layout_.obs_dim, layout_.num_modules(),
                                                            layout_.goal_dim(), layout_.action_dim},
                                         init);
  }

  static sim::fixtures::PointMassConfig Config() {
    sim::fixtures::PointMassConfig config;
    config.modules = {"reach", "reach", "distractor"};
    config.episode_steps = 12;
    return config;
  }

  replay::TransitionBatch Sample(int n, uint64_t index) {
    replay::TransitionBatch batch;
    engine::Rng rng(3, "sample", index);
    replay_.Sample({0.4, 0.4, 0.2}, n, rng, batch);
    return batch;
  }

  float RealReward(const replay::TransitionBatch& batch, int j) {
    std::vector<float> ag(layout_.ag_dim);
    env_.AchievedGoal(batch.data.o2.col(j).data(), ag.data());
    const int m = batch.module[j];
    return env_.Reward(m, ag.data(), batch.data.g.col(j).data() + layout_.goal_offset(m));
  }

  sim::fixtures::PointMassEnv env_;
  engine::EnvLayout layout_;
  RandomAgent random_;
  replay::ModuleReplay replay_;
  std::vector<int> slots_;
  std::unique_ptr<learners::Ddpg> ddpg_;
};

TEST_F(FgrsTest, RelabelsExactlyTheFractionOnlyInTheModulesSlotWithRealRewards) {
  ReplayingModel model(replay_.store(), slots_, layout_.obs_dim, layout_.episode_steps);
  FgrsConfig config;
  config.fraction = 0.8;
  Fgrs fgrs(config, env_, model);
  replay::TransitionBatch batch = Sample(250, 0);
  const replay::TransitionBatch before = batch;
  engine::Rng rng(4, "fgrs");
  const FgrsStats stats = fgrs.Relabel(batch, replay_.store(), *ddpg_, rng);
  EXPECT_EQ(stats.relabeled, 200);
  ASSERT_EQ(fgrs.chosen().size(), 200u);
  std::vector<char> chosen(250, 0);
  for (int j : fgrs.chosen()) chosen[j] = 1;
  for (int j = 0; j < 250; ++j) {
    const int m = batch.module[j];
    EXPECT_EQ(m, before.module[j]);  // FGRS keeps the substituted module
    const int offset = layout_.goal_offset(m), dim = layout_.modules[m].goal_dim;
    for (int i = 0; i < layout_.goal_dim(); ++i) {
      if (i < offset || i >= offset + dim) {
        EXPECT_EQ(batch.data.g(i, j), 0.0f) << j;
      }
    }
    EXPECT_EQ(batch.data.r(0, j), RealReward(batch, j)) << j;
    EXPECT_TRUE(batch.data.o.col(j) == before.data.o.col(j));
    EXPECT_TRUE(batch.data.u.col(j) == before.data.u.col(j));
    if (!chosen[j]) {
      EXPECT_TRUE(batch.data.g.col(j) == before.data.g.col(j)) << j;
    }
  }
  EXPECT_GT(stats.imagined_steps, 200);  // h̃ ≥ 1 for every rollout
}

TEST_F(FgrsTest, AHorizonOfKGivesHersFutureGoalAtTPlusOnePlusK) {
  ReplayingModel model(replay_.store(), slots_, layout_.obs_dim, layout_.episode_steps);
  FgrsConfig config;
  config.fraction = 1.0;
  config.predict = models::PredictMode::kMean;
  for (int k : {0, 1, 3, 7}) {
    Fgrs fgrs(config, env_, model);
    fgrs.set_fixed_horizon(k);
    replay::TransitionBatch batch = Sample(120, 10 + k);
    engine::Rng rng(5, "fgrs", k);
    fgrs.Relabel(batch, replay_.store(), *ddpg_, rng);
    int checked = 0;
    std::vector<float> ag(layout_.ag_dim);
    for (int j = 0; j < batch.size(); ++j) {
      const int t_end = batch.step[j] + 1 + k;
      if (t_end > layout_.episode_steps) continue;  // past the episode's end
      const int m = batch.module[j];
      const engine::ModuleInfo& info = layout_.modules[m];
      env_.AchievedGoal(replay_.store().obs(batch.slot[j], t_end), ag.data());
      for (int d = 0; d < info.goal_dim; ++d) {
        EXPECT_EQ(batch.data.g(layout_.goal_offset(m) + d, j), ag[info.ag_offset + d])
            << "k " << k << " column " << j;
      }
      ++checked;
    }
    EXPECT_GT(checked, 30) << k;
    if (k == 0) {  // ĝ = ag_{t+1}: every relabeled row is a success
      for (int j = 0; j < batch.size(); ++j) EXPECT_EQ(batch.data.r(0, j), 0.0f);
    }
  }
}

TEST_F(FgrsTest, SameStreamSameRelabeling) {
  ReplayingModel model(replay_.store(), slots_, layout_.obs_dim, layout_.episode_steps);
  Fgrs fgrs(FgrsConfig{}, env_, model);
  replay::TransitionBatch a = Sample(100, 20), b = a;
  engine::Rng r1(6, "fgrs"), r2(6, "fgrs");
  fgrs.Relabel(a, replay_.store(), *ddpg_, r1);
  fgrs.Relabel(b, replay_.store(), *ddpg_, r2);
  EXPECT_TRUE(a.data.g == b.data.g);
  EXPECT_TRUE(a.data.r == b.data.r);
}

// One worker's columns (worker_chunks): round(x·count) of them relabeled, none outside the
// range touched, and the outcome independent of what the other columns hold.
TEST_F(FgrsTest, AWorkersColumnsAreRelabeledOnTheirOwn) {
  ReplayingModel model(replay_.store(), slots_, layout_.obs_dim, layout_.episode_steps);
  Fgrs fgrs(FgrsConfig{}, env_, model);
  const replay::TransitionBatch before = Sample(100, 21);
  replay::TransitionBatch a = before, b = before;
  for (int j = 0; j < 100; ++j) {  // b: other goals and rewards outside the chunk
    if (j >= 40 && j < 80) continue;
    b.data.g.col(j).setConstant(7.0f);
    b.data.r(0, j) = 5.0f;
  }
  const replay::TransitionBatch b_before = b;
  engine::Rng r1(6, "chunk"), r2(6, "chunk");
  const FgrsStats sa = fgrs.Relabel(a, 40, 40, replay_.store(), *ddpg_, r1);
  const std::vector<int> chosen = fgrs.chosen();
  const FgrsStats sb = fgrs.Relabel(b, 40, 40, replay_.store(), *ddpg_, r2);
  EXPECT_EQ(sa.relabeled, 32);  // round(0.8 · 40)
  EXPECT_EQ(sb.relabeled, sa.relabeled);
  EXPECT_EQ(sb.fgrs_positive, sa.fgrs_positive);
  EXPECT_EQ(sb.goal_shift_sum, sa.goal_shift_sum);
  ASSERT_EQ(chosen.size(), 32u);
  for (int j : chosen) EXPECT_TRUE(j >= 40 && j < 80) << j;
  EXPECT_TRUE(a.data.g.middleCols(40, 40) == b.data.g.middleCols(40, 40));
  EXPECT_TRUE(a.data.r.middleCols(40, 40) == b.data.r.middleCols(40, 40));
  EXPECT_FALSE(a.data.g.middleCols(40, 40) == before.data.g.middleCols(40, 40));
  for (int j = 0; j < 100; ++j) {
    if (j >= 40 && j < 80) continue;
    EXPECT_TRUE(a.data.g.col(j) == before.data.g.col(j)) << j;
    EXPECT_TRUE(b.data.g.col(j) == b_before.data.g.col(j)) << j;
    EXPECT_EQ(a.data.r(0, j), before.data.r(0, j)) << j;
    EXPECT_EQ(a.future_step[j], before.future_step[j]) << j;
  }
}

// A model that must not be asked: the goal-noise control rolls nothing out.
class UnusedModel final : public models::DynamicsModel {
 public:
  int members() const override { return 3; }
  int state_dim() const override { return 0; }
  int action_dim() const override { return 0; }
  void PredictNextState(const std::vector<int>&, const nn::ConstMatrixRef&,
                        const nn::ConstMatrixRef&, models::PredictMode, engine::Rng*,
                        nn::MatrixRef) override {
    ADD_FAILURE() << "the goal-noise control queried the model";
  }
  void MemberDisagreement(const nn::ConstMatrixRef&, const nn::ConstMatrixRef&,
                          nn::MatrixRef) override {
    ADD_FAILURE() << "the goal-noise control queried the model";
  }
};

// goal_source = "noise" (the control "HER + goal noise"): the same columns as FGRS, each goal
// HER's future goal plus N(0, σ²) in the module's slot only, the reward the real one; σ = 0
// gives HER's goal exactly, so the noise is the only difference from HER on those columns.
TEST_F(FgrsTest, NoiseGoalsAreHersFutureGoalPlusIsotropicNoiseOfTheGivenScale) {
  UnusedModel model;
  FgrsConfig config;
  config.fraction = 0.8;
  config.goal_source = GoalSource::kNoise;
  for (double sigma : {0.0, 0.3}) {
    config.goal_noise = sigma;
    Fgrs fgrs(config, env_, model);
    replay::TransitionBatch batch = Sample(2000, 30);
    const replay::TransitionBatch before = batch;
    engine::Rng rng(7, "fgrs");
    const FgrsStats stats = fgrs.Relabel(batch, replay_.store(), *ddpg_, rng);
    EXPECT_EQ(stats.relabeled, 1600);
    EXPECT_EQ(stats.imagined_steps, 0);
    std::vector<char> chosen(batch.size(), 0);
    for (int j : fgrs.chosen()) chosen[j] = 1;
    double sum = 0, sumsq = 0;
    int64_t values = 0;
    std::vector<float> ag(layout_.ag_dim);
    for (int j = 0; j < batch.size(); ++j) {
      const int m = batch.module[j];
      const engine::ModuleInfo& info = layout_.modules[m];
      const int offset = layout_.goal_offset(m);
      ASSERT_EQ(info.goal_dim, 2);
      EXPECT_EQ(batch.data.r(0, j), RealReward(batch, j)) << j;
      for (int i = 0; i < layout_.goal_dim(); ++i) {
        if (i < offset || i >= offset + info.goal_dim) {
          EXPECT_EQ(batch.data.g(i, j), 0.0f);
        }
      }
      if (!chosen[j]) {
        EXPECT_TRUE(batch.data.g.col(j) == before.data.g.col(j)) << j;
        continue;
      }
      // g_new: the replay's future goal, or (the replay kept the episode's goal) one drawn here;
      // only the former is known to the test, so the noise is measured on those columns.
      if (before.future_step[j] < 0) continue;
      for (int d = 0; d < info.goal_dim; ++d) {
        const double n = double(batch.data.g(offset + d, j)) - before.data.g(offset + d, j);
        sum += n;
        sumsq += n * n;
        ++values;
      }
    }
    ASSERT_GT(values, 1500);
    const double mean = sum / values, std = std::sqrt(sumsq / values - mean * mean);
    if (sigma == 0) {
      EXPECT_EQ(sumsq, 0.0);
    } else {  // ~2 500 draws: the sample std is within 5 % of σ, the mean within 4 σ/√n
      EXPECT_NEAR(std, sigma, 0.05 * sigma);
      EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(double(values)));
      // Every slot here is 2-D, where E‖n‖ = σ·√(π/2): the recorded goal shift measures it.
      EXPECT_NEAR(stats.goal_shift_sum / stats.relabeled, sigma * std::sqrt(M_PI / 2),
                  0.05 * sigma);
    }
  }
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
