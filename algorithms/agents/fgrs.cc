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
    auto goals = f.ws_.goals.rightCols(f.ws_.goals.cols() / 2).leftCols(k);
    auto descriptors = f.ws_.descriptors.rightCols(f.ws_.descriptors.cols() / 2).leftCols(k);
    for (int c = 0; c < k; ++c) {
      goals.col(c) = f.ws_.goals.col(active[c]);
      descriptors.col(c) = f.ws_.descriptors.col(active[c]);
    }
    if (f.own_actor_) {
      ddpg_.ActBatchOn(f.actor_copy_, f.act_in_, states, descriptors, goals, actions);
    } else {
      ddpg_.ActBatch(states, descriptors, goals, f.target_actor_, actions);
    }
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
  ws_.ag.resize(layout_.ag_dim);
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

FgrsStats Fgrs::Relabel(replay::TransitionBatch& batch, int begin, int n,
                        const replay::EpisodeStore& store, learners::Ddpg& ddpg, engine::Rng& rng) {
  IM3HRL_DEMAND(begin >= 0 && n >= 0 && begin + n <= batch.size(),
                "FGRS columns [" << begin << ", " << begin + n << ") of " << batch.size());
  FgrsStats stats;
  if (n == 0) return stats;
  ChooseColumns(begin, n, static_cast<int>(std::lround(config_.fraction * n)), rng);
  Reserve(n);
  PrepareRollouts(batch, store, rng);
  if (!noise_goals_) RollOut(ddpg, rng);
  WriteGoals(batch, stats);
  stats.relabeled = static_cast<int>(ws_.chosen.size());
  CountHerRows(batch, n, stats);
  return stats;
}

void Fgrs::ChooseColumns(int begin, int n, int k, engine::Rng& rng) {
  // Which columns: a uniform subset of exactly k (partial Fisher–Yates).
  ws_.order.resize(n);
  for (int j = 0; j < n; ++j) ws_.order[j] = begin + j;
  for (int i = 0; i < k; ++i) {
    const int pick = i + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(n - i)));
    std::swap(ws_.order[i], ws_.order[pick]);
  }
  ws_.chosen.assign(ws_.order.begin(), ws_.order.begin() + k);
  std::sort(ws_.chosen.begin(), ws_.chosen.end());  // column order: a fixed, readable draw order
}

void Fgrs::Reserve(int n) {
  const int obs_dim = layout_.obs_dim, goal_dim = layout_.goal_dim();
  if (ws_.start.cols() < n) {
    ws_.start.resize(obs_dim, n);
    ws_.end.resize(obs_dim, n);
    ws_.goals.resize(goal_dim, 2 * n);  // right half: the policy's gathered columns
    if (noise_goals_) ws_.noisy_goals.resize(goal_dim, n);
    ws_.descriptors.resize(layout_.num_modules(), 2 * n);
  }
}

// Per chosen column: g_new (the replay's HER goal, or one drawn here at t_f), the rollout's
// start s_{t+1}, h̃ and the member (or, for the goal-noise control, the noisy goal).
void Fgrs::PrepareRollouts(replay::TransitionBatch& batch, const replay::EpisodeStore& store,
                           engine::Rng& rng) {
  const int k = static_cast<int>(ws_.chosen.size());
  const int steps = layout_.episode_steps;
  ws_.horizon.resize(k);
  ws_.member.resize(k);
  for (int c = 0; c < k; ++c) {
    const int j = ws_.chosen[c];
    const int m = batch.module[j];
    const engine::ModuleInfo& info = layout_.modules[m];
    const int offset = layout_.goal_offset(m);
    // g_new: HER future of m̂ — the replay's if it relabeled this column, else drawn here.
    int t_future = batch.future_step[j];
    if (t_future < 0) {
      const int t = batch.step[j];
      t_future = std::min(steps, t + 1 + static_cast<int>(rng.Uniform() * (steps - t)));
      env_.AchievedGoal(store.obs(batch.slot[j], t_future), ws_.ag.data());
      batch.data.g.col(j).setZero();
      for (int d = 0; d < info.goal_dim; ++d)
        batch.data.g(offset + d, j) = ws_.ag[info.ag_offset + d];
    }
    ws_.goals.col(c) = batch.data.g.col(j);
    ws_.descriptors.col(c).setZero();
    ws_.descriptors(m, c) = 1.0f;
    ws_.start.col(c) = batch.data.o2.col(j);
    if (noise_goals_) {  // the control: g_new plus isotropic noise, no model
      for (int d = 0; d < info.goal_dim; ++d) {
        ws_.noisy_goals(offset + d, c) =
            ws_.goals(offset + d, c) + static_cast<float>(config_.goal_noise * rng.Normal());
      }
      continue;
    }
    ws_.horizon[c] =
        fixed_horizon_ >= 0
            ? fixed_horizon_
            : 1 + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(config_.max_horizon)));
    ws_.member[c] = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(model_.members())));
  }
}

void Fgrs::RollOut(learners::Ddpg& ddpg, engine::Rng& rng) {
  const int k = static_cast<int>(ws_.chosen.size());
  // Neither the actor nor the model learns during the rollouts: their weights' bf16 rounding is
  // made once, not at every step (same bits), and the actor's batches spread over the threads.
  // Thawed on every exit, exceptions included.
  // With an own actor: its copy, frozen here, instead of Ddpg's batch acting.
  if (own_actor_) {
    nn::Mlp& source = target_actor_ ? ddpg.target_actor() : ddpg.actor();
    if (!actor_copied_) {
      actor_copy_ = source;
      actor_copied_ = true;
    } else {
      actor_copy_.params() = source.params();
    }
  }
  struct Frozen {
    learners::Ddpg& ddpg;
    models::DynamicsModel& model;
    nn::Mlp* own;
    Frozen(learners::Ddpg& d, bool target, models::DynamicsModel& m, nn::Mlp* own_actor)
        : ddpg(d), model(m), own(own_actor) {
      if (own != nullptr) {
        own->FreezeWeights();
      } else {
        ddpg.BeginBatchActing(target);
      }
      try {
        model.FreezeWeights();
      } catch (...) {  // the destructor does not run for a constructor that throws
        model.ThawWeights();
        ThawActor();
        throw;
      }
    }
    void ThawActor() {
      if (own != nullptr) {
        own->ThawWeights();
      } else {
        ddpg.EndBatchActing();
      }
    }
    void Thaw() {
      model.ThawWeights();
      ThawActor();
    }
    ~Frozen() {
      try {
        Thaw();  // only on an exception's way out: Thaw() below has already run otherwise
      } catch (...) {
      }
    }
  };
  ActorPolicy policy(*this, ddpg, rng);
  Frozen frozen(ddpg, target_actor_, model_, own_actor_ ? &actor_copy_ : nullptr);
  rollout_.Run(ws_.start.leftCols(k), ws_.horizon, ws_.member, policy, options_, &rng,
               ws_.end.leftCols(k), &ws_.steps_taken);
  frozen.Thaw();
}

// ĝ into m̂'s goal slot and the reward of the REAL next state against it.
void Fgrs::WriteGoals(replay::TransitionBatch& batch, FgrsStats& stats) {
  const int k = static_cast<int>(ws_.chosen.size());
  for (int c = 0; c < k; ++c) {
    const int j = ws_.chosen[c];
    const int m = batch.module[j];
    const engine::ModuleInfo& info = layout_.modules[m];
    const int offset = layout_.goal_offset(m);
    if (!noise_goals_) env_.AchievedGoal(ws_.end.col(c).data(), ws_.ag.data());  // ĝ = f_m̂(ŝ)
    double shift = 0;
    for (int d = 0; d < info.goal_dim; ++d) {
      const float g_hat =
          noise_goals_ ? ws_.noisy_goals(offset + d, c) : ws_.ag[info.ag_offset + d];
      const double diff = double(g_hat) - ws_.goals(offset + d, c);
      shift += diff * diff;
      batch.data.g(offset + d, j) = g_hat;
    }
    stats.goal_shift_sum += std::sqrt(shift);
    if (!noise_goals_) stats.imagined_steps += ws_.steps_taken[c];
    // The reward of the real next state against the imagined goal.
    env_.AchievedGoal(batch.data.o2.col(j).data(), ws_.ag.data());
    batch.data.r(0, j) = env_.Reward(m, ws_.ag.data(), batch.data.g.col(j).data() + offset);
    batch.future_step[j] = -1;  // no longer a HER goal
    stats.fgrs_positive += batch.data.r(0, j) == 0.0f ? 1 : 0;
  }
}

void Fgrs::CountHerRows(const replay::TransitionBatch& batch, int n, FgrsStats& stats) const {
  const int k = static_cast<int>(ws_.chosen.size());
  for (int i = k; i < n; ++i) {
    const int j = ws_.order[i];
    if (batch.future_step[j] < 0) continue;
    ++stats.her_rows;
    stats.her_positive += batch.data.r(0, j) == 0.0f ? 1 : 0;
  }
}

void Fgrs::CopyRangeFrom(const Fgrs& other) {
  observed_ = other.observed_;
  low_ = other.low_;
  high_ = other.high_;
  options_.clip_low = other.options_.clip_low;
  options_.clip_high = other.options_.clip_high;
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
