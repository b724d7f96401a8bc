#include "algorithms/models/model_rollout.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine/core/check.h"

namespace im3hrl::algorithms::models {

void RolloutOptions::Validate() const {
  using engine::Require;
  Require(std::isfinite(disagreement_threshold) && disagreement_threshold >= 0,
          "disagreement_threshold", disagreement_threshold, "must be >= 0 (0: off)");
  Require(clip_low.size() == clip_high.size(), "clip_low", clip_low.size(),
          "needs as many entries as clip_high (both empty: no clipping)");
  for (Eigen::Index i = 0; i < clip_low.size(); ++i) {
    Require(clip_low[i] <= clip_high[i], "clip_low", clip_low[i],
            "must not exceed clip_high in any dimension");
  }
}

ModelRollout::ModelRollout(DynamicsModel& model) : model_(&model) {
  member_start_.resize(model.members() + 1);
}

void ModelRollout::Reserve(int n) {
  if (n <= capacity_) return;
  capacity_ = n;
  model_->Reserve(n);
  state_.resize(model_->state_dim(), n);
  next_.resize(model_->state_dim(), n);
  action_.resize(model_->action_dim(), n);
  spread_.resize(1, n);
  target_.reserve(n);
  active_.reserve(n);
  active_member_.reserve(n);
}

template <typename Keep>
int ModelRollout::Compact(int active, Eigen::MatrixXf& state, Eigen::MatrixXf* action, Keep keep) {
  int kept = 0;
  for (int c = 0; c < active; ++c) {
    if (!keep(c)) continue;
    if (kept != c) {
      state.col(kept) = state.col(c);
      if (action != nullptr) action->col(kept) = action->col(c);
      active_[kept] = active_[c];
      active_member_[kept] = active_member_[c];
    }
    ++kept;
  }
  active_.resize(kept);
  active_member_.resize(kept);
  return kept;
}

void ModelRollout::Run(const nn::ConstMatrixRef& start_state, const std::vector<int>& horizon,
                       const std::vector<int>& member, RolloutPolicy& policy,
                       const RolloutOptions& options, engine::Rng* rng, nn::MatrixRef end_state,
                       std::vector<int>* steps_taken) {
  const int s = model_->state_dim();
  const int n = static_cast<int>(start_state.cols());
  const int members = model_->members();
  options.Validate();
  IM3HRL_DEMAND(start_state.rows() == s && end_state.rows() == s && end_state.cols() == n &&
                    static_cast<int>(horizon.size()) == n && static_cast<int>(member.size()) == n &&
                    steps_taken != nullptr,
                "ModelRollout::Run shapes: start "
                    << start_state.rows() << "x" << n << ", end " << end_state.rows() << "x"
                    << end_state.cols() << ", " << horizon.size() << " horizons, " << member.size()
                    << " members");
  const bool clip = options.clip_low.size() > 0;
  IM3HRL_DEMAND(!clip || options.clip_low.size() == s,
                "clip range has " << options.clip_low.size() << " dims, states " << s);
  IM3HRL_DEMAND(rng != nullptr ||
                    (options.mode == PredictMode::kMean && options.goal_step == GoalStep::kLast),
                "sampled predictions and uniform goal steps need an rng");
  Reserve(n);
  std::vector<int>& steps = *steps_taken;
  steps.assign(n, 0);

  // Draw order (1): the goal steps, column by column.
  target_.resize(n);
  for (int j = 0; j < n; ++j) {
    IM3HRL_DEMAND(horizon[j] >= 0, "column " << j << " has horizon " << horizon[j]);
    IM3HRL_DEMAND(member[j] >= 0 && member[j] < members,
                  "column " << j << " has member " << member[j] << " of " << members);
    target_[j] = options.goal_step == GoalStep::kUniform
                     ? static_cast<int>(rng->UniformInt(static_cast<uint64_t>(horizon[j]) + 1))
                     : horizon[j];
  }

  // Active order: a stable counting sort of the columns with steps to take, by member.
  std::fill(member_start_.begin(), member_start_.end(), 0);
  for (int j = 0; j < n; ++j) {
    if (target_[j] > 0) {
      ++member_start_[member[j] + 1];
    } else {
      end_state.col(j) = start_state.col(j);
    }
  }
  for (int m = 0; m < members; ++m) member_start_[m + 1] += member_start_[m];
  int active = member_start_[members];
  active_.resize(active);
  active_member_.resize(active);
  for (int j = 0; j < n; ++j) {
    if (target_[j] == 0) continue;
    const int slot = member_start_[member[j]]++;
    active_[slot] = j;
    active_member_[slot] = member[j];
    state_.col(slot) = start_state.col(j);
  }

  const float threshold = static_cast<float>(options.disagreement_threshold);
  for (int t = 0; active > 0; ++t) {
    // Invariant: slot c holds column active_[c] after t steps, with target_ > t.
    policy.Act(active_, state_.leftCols(active), action_.leftCols(active));
    if (options.disagreement_threshold > 0) {
      model_->MemberDisagreement(state_.leftCols(active), action_.leftCols(active),
                                 spread_.leftCols(active));
      active = Compact(active, state_, &action_, [&](int c) {
        if (spread_(0, c) <= threshold) return true;  // NaN stops too
        end_state.col(active_[c]) = state_.col(c);
        steps[active_[c]] = t;
        return false;
      });
      if (active == 0) break;
    }
    nn::MatrixRef next = next_.leftCols(active);
    model_->PredictNextState(active_member_, state_.leftCols(active), action_.leftCols(active),
                             options.mode, rng, next);
    if (clip) {
      for (int c = 0; c < active; ++c) {
        next.col(c) = next.col(c).cwiseMax(options.clip_low).cwiseMin(options.clip_high);
      }
    }
    const int taken = t + 1;
    active = Compact(active, next_, nullptr, [&](int c) {
      const int j = active_[c];
      if (taken < target_[j]) return true;
      end_state.col(j) = next_.col(c);
      steps[j] = taken;
      return false;
    });
    state_.swap(next_);  // O(1): swaps the buffers, allocates nothing
  }
}

}  // namespace im3hrl::algorithms::models
