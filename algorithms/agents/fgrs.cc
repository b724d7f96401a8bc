#include "algorithms/agents/fgrs.h"

#include <algorithm>
#include <cmath>

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::algorithms::agents {

using engine::Require;

void FgrsConfig::Validate() const {
  Require(fraction >= 0 && fraction <= 1, "fraction", fraction, "must be in [0, 1]");
  Require(max_horizon >= 1 && max_horizon <= 1000, "max_horizon", max_horizon,
          "must be in [1, 1000]");
  Require(std::isfinite(action_noise) && action_noise >= 0, "action_noise", action_noise,
          "must be >= 0");
  Require(std::isfinite(goal_noise) && goal_noise >= 0, "goal_noise", goal_noise, "must be >= 0");
}

// The low-level actor on each rollout's (g_new, m̂), batched over the active rollouts.
class Fgrs::ActorPolicy final : public models::RolloutPolicy {
 public:
  ActorPolicy(Fgrs& fgrs, learners::Ddpg& ddpg, engine::Rng& rng)
      : fgrs_(fgrs), ddpg_(ddpg), rng_(rng) {}

  void Act(const std::vector<int>& active, const nn::ConstMatrixRef& states,
           nn::MatrixRef actions) override {
    const int k = static_cast<int>(active.size());
    Fgrs& f = fgrs_;
    auto goals = f.goals_.rightCols(f.goals_.cols() / 2).leftCols(k);
    auto descriptors = f.descriptors_.rightCols(f.descriptors_.cols() / 2).leftCols(k);
    for (int c = 0; c < k; ++c) {
      goals.col(c) = f.goals_.col(active[c]);
      descriptors.col(c) = f.descriptors_.col(active[c]);
    }
    ddpg_.ActBatch(states, descriptors, goals, f.target_actor_, actions);
    if (f.config_.action_noise > 0) {
      const float max_u = static_cast<float>(ddpg_.config().max_u);
      const float std = static_cast<float>(f.config_.action_noise) * max_u;
      for (Eigen::Index i = 0; i < actions.size(); ++i) {
        const float a = actions.data()[i] + std * static_cast<float>(rng_.Normal());
        actions.data()[i] = std::min(std::max(a, -max_u), max_u);
      }
    }
  }

 private:
  Fgrs& fgrs_;
  learners::Ddpg& ddpg_;
  engine::Rng& rng_;
};

Fgrs::Fgrs(const FgrsConfig& config, const engine::ModularGoalEnv& env,
           models::DynamicsModel& model)
    : config_(config), env_(env), model_(model), layout_(env.layout()), rollout_(model) {
  config_.Validate();
  options_.mode = config_.predict;
  options_.disagreement_threshold = config_.disagreement_threshold;
  options_.goal_step = config_.goal_step;
  target_actor_ = config_.actor == RolloutActor::kTarget;
  noise_goals_ = config_.goal_source == GoalSource::kNoise;
  ag_.resize(layout_.ag_dim);
}

void Fgrs::Observe(const Eigen::Ref<const Eigen::MatrixXf>& obs) {
  if (obs.cols() == 0) return;
  const Eigen::VectorXf lo = obs.rowwise().minCoeff(), hi = obs.rowwise().maxCoeff();
  if (!observed_) {
    low_ = lo;
    high_ = hi;
    observed_ = true;
  } else {
    low_ = low_.cwiseMin(lo);
    high_ = high_.cwiseMax(hi);
  }
  if (config_.clip_to_observed) {
    options_.clip_low = low_;
    options_.clip_high = high_;
  }
}

FgrsStats Fgrs::Relabel(replay::TransitionBatch& batch, const replay::EpisodeStore& store,
                        learners::Ddpg& ddpg, engine::Rng& rng) {
  const int n = batch.size();
  FgrsStats stats;
  if (n == 0) return stats;
  ChooseColumns(n, static_cast<int>(std::lround(config_.fraction * n)), rng);
  Reserve(n);
  PrepareRollouts(batch, store, rng);
  if (!noise_goals_) RollOut(ddpg, rng);
  WriteGoals(batch, stats);
  stats.relabeled = static_cast<int>(chosen_.size());
  CountHerRows(batch, stats);
  return stats;
}

void Fgrs::ChooseColumns(int n, int k, engine::Rng& rng) {
  // Which columns: a uniform subset of exactly k (partial Fisher–Yates).
  order_.resize(n);
  for (int j = 0; j < n; ++j) order_[j] = j;
  for (int i = 0; i < k; ++i) {
    const int pick = i + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(n - i)));
    std::swap(order_[i], order_[pick]);
  }
  chosen_.assign(order_.begin(), order_.begin() + k);
  std::sort(chosen_.begin(), chosen_.end());  // column order: a fixed, readable draw order
}

void Fgrs::Reserve(int n) {
  const int obs_dim = layout_.obs_dim, goal_dim = layout_.goal_dim();
  if (start_.cols() < n) {
    start_.resize(obs_dim, n);
    end_.resize(obs_dim, n);
    goals_.resize(goal_dim, 2 * n);  // right half: the policy's gathered columns
    if (noise_goals_) noisy_goals_.resize(goal_dim, n);
    descriptors_.resize(layout_.num_modules(), 2 * n);
  }
}

// Per chosen column: g_new (the replay's HER goal, or one drawn here at t_f), the rollout's
// start s_{t+1}, h̃ and the member (or, for the goal-noise control, the noisy goal).
void Fgrs::PrepareRollouts(replay::TransitionBatch& batch, const replay::EpisodeStore& store,
                           engine::Rng& rng) {
  const int k = static_cast<int>(chosen_.size());
  const int steps = layout_.episode_steps;
  horizon_.resize(k);
  member_.resize(k);
  for (int c = 0; c < k; ++c) {
    const int j = chosen_[c];
    const int m = batch.module[j];
    const engine::ModuleInfo& info = layout_.modules[m];
    const int offset = layout_.goal_offset(m);
    // g_new: HER future of m̂ — the replay's if it relabeled this column, else drawn here.
    int t_future = batch.future_step[j];
    if (t_future < 0) {
      const int t = batch.step[j];
      t_future = std::min(steps, t + 1 + static_cast<int>(rng.Uniform() * (steps - t)));
      env_.AchievedGoal(store.obs(batch.slot[j], t_future), ag_.data());
      batch.data.g.col(j).setZero();
      for (int d = 0; d < info.goal_dim; ++d) batch.data.g(offset + d, j) = ag_[info.ag_offset + d];
    }
    goals_.col(c) = batch.data.g.col(j);
    descriptors_.col(c).setZero();
    descriptors_(m, c) = 1.0f;
    start_.col(c) = batch.data.o2.col(j);
    if (noise_goals_) {  // the control: g_new plus isotropic noise, no model
      for (int d = 0; d < info.goal_dim; ++d) {
        noisy_goals_(offset + d, c) =
            goals_(offset + d, c) + static_cast<float>(config_.goal_noise * rng.Normal());
      }
      continue;
    }
    horizon_[c] =
        fixed_horizon_ >= 0
            ? fixed_horizon_
            : 1 + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(config_.max_horizon)));
    member_[c] = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(model_.members())));
  }
}

void Fgrs::RollOut(learners::Ddpg& ddpg, engine::Rng& rng) {
  const int k = static_cast<int>(chosen_.size());
  // Neither the actor nor the model learns during the rollouts: their weights' bf16 rounding is
  // made once, not at every step (same bits), and the actor's batches spread over the threads.
  // Thawed on every exit, exceptions included.
  struct Frozen {
    learners::Ddpg& ddpg;
    models::DynamicsModel& model;
    Frozen(learners::Ddpg& d, bool target, models::DynamicsModel& m) : ddpg(d), model(m) {
      ddpg.BeginBatchActing(target);
      try {
        model.FreezeWeights();
      } catch (...) {  // the destructor does not run for a constructor that throws
        model.ThawWeights();
        ddpg.EndBatchActing();
        throw;
      }
    }
    void Thaw() {
      model.ThawWeights();
      ddpg.EndBatchActing();
    }
    ~Frozen() {
      try {
        Thaw();  // only on an exception's way out: Thaw() below has already run otherwise
      } catch (...) {
      }
    }
  };
  ActorPolicy policy(*this, ddpg, rng);
  Frozen frozen(ddpg, target_actor_, model_);
  rollout_.Run(start_.leftCols(k), horizon_, member_, policy, options_, &rng, end_.leftCols(k),
               &steps_taken_);
  frozen.Thaw();
}

// ĝ into m̂'s goal slot and the reward of the REAL next state against it.
void Fgrs::WriteGoals(replay::TransitionBatch& batch, FgrsStats& stats) {
  const int k = static_cast<int>(chosen_.size());
  for (int c = 0; c < k; ++c) {
    const int j = chosen_[c];
    const int m = batch.module[j];
    const engine::ModuleInfo& info = layout_.modules[m];
    const int offset = layout_.goal_offset(m);
    if (!noise_goals_) env_.AchievedGoal(end_.col(c).data(), ag_.data());  // ĝ = f_m̂(ŝ)
    double shift = 0;
    for (int d = 0; d < info.goal_dim; ++d) {
      const float g_hat = noise_goals_ ? noisy_goals_(offset + d, c) : ag_[info.ag_offset + d];
      const double diff = double(g_hat) - goals_(offset + d, c);
      shift += diff * diff;
      batch.data.g(offset + d, j) = g_hat;
    }
    stats.goal_shift_sum += std::sqrt(shift);
    if (!noise_goals_) stats.imagined_steps += steps_taken_[c];
    // The reward of the real next state against the imagined goal.
    env_.AchievedGoal(batch.data.o2.col(j).data(), ag_.data());
    batch.data.r(0, j) = env_.Reward(m, ag_.data(), batch.data.g.col(j).data() + offset);
    batch.future_step[j] = -1;  // no longer a HER goal
    stats.fgrs_positive += batch.data.r(0, j) == 0.0f ? 1 : 0;
  }
}

void Fgrs::CountHerRows(const replay::TransitionBatch& batch, FgrsStats& stats) const {
  const int n = batch.size(), k = static_cast<int>(chosen_.size());
  for (int i = k; i < n; ++i) {
    const int j = order_[i];
    if (batch.future_step[j] < 0) continue;
    ++stats.her_rows;
    stats.her_positive += batch.data.r(0, j) == 0.0f ? 1 : 0;
  }
}

void Fgrs::Archive(engine::StateArchive& a) {
  a.Value("observed", observed_);
  a.List("low", low_);
  a.List("high", high_);
  if (!a.loading()) return;
  if (low_.size() != high_.size() || (observed_ && low_.size() != layout_.obs_dim)) {
    throw engine::InputError("saved FGRS range has the wrong size");
  }
  if (observed_ && config_.clip_to_observed) {
    options_.clip_low = low_;
    options_.clip_high = high_;
  }
}

}  // namespace im3hrl::algorithms::agents
