#include "algorithms/replay/flat_replay.h"

#include <algorithm>
#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::algorithms::replay {

FlatReplay::FlatReplay(const engine::ModularGoalEnv& env, const ReplayConfig& config, int workers,
                       int new_episodes, FlatReward reward, double threshold_m)
    : env_(env),
      layout_(env.layout()),
      config_(config),
      reward_(reward),
      threshold_m_(threshold_m),
      capacity_(config.EpisodesPerBuffer(env.layout().episode_steps, workers)),
      store_(layout_, config.StoreCapacity(1, capacity_, int64_t{new_episodes} + 1),
             /*full_goals=*/true) {
  ag_scratch_.resize(layout_.ag_dim);
}

void FlatReplay::Store(const engine::Episode& episode, engine::Rng& rng) {
  int position = -1;
  if (size() >= capacity_) {
    position = static_cast<int>(rng.UniformInt(slots_.size()));
    store_.Release(slots_[position]);
  }
  const int slot = store_.Add(episode);
  store_.Retain(slot);
  if (position < 0) {
    slots_.push_back(slot);
  } else {
    slots_[position] = slot;
  }
  store_.Retain(slot);  // the new list's reference, dropped by ClearNew
  new_slots_.push_back(slot);
}

void FlatReplay::ClearNew() {
  for (int slot : new_slots_) store_.Release(slot);
  new_slots_.clear();
}

float FlatReplay::Reward(const float* ag, const float* goal) const {
  if (reward_ == FlatReward::kConcatenated) {
    double sum = 0;
    for (int m = 0; m < layout_.num_modules(); ++m) {
      const engine::ModuleInfo& info = layout_.modules[m];
      const float* a = ag + info.ag_offset;
      const float* g = goal + layout_.goal_offset(m);
      for (int d = 0; d < info.goal_dim; ++d) sum += (double(a[d]) - g[d]) * (double(a[d]) - g[d]);
    }
    return std::sqrt(sum) <= threshold_m_ ? 0.0f : -1.0f;
  }
  for (int m = 0; m < layout_.num_modules(); ++m) {
    if (env_.Reward(m, ag, goal + layout_.goal_offset(m)) != 0.0f) return -1.0f;
  }
  return 0.0f;
}

void FlatReplay::WriteTransition(int slot, int t, bool relabel, int t_future,
                                 TransitionBatch& batch, int column) const {
  auto goal = batch.data.g.col(column);
  if (relabel) {
    env_.AchievedGoal(store_.obs(slot, t_future), ag_scratch_.data());
    for (int m = 0; m < layout_.num_modules(); ++m) {
      const engine::ModuleInfo& info = layout_.modules[m];
      for (int d = 0; d < info.goal_dim; ++d) {
        goal(layout_.goal_offset(m) + d) = ag_scratch_[info.ag_offset + d];
      }
    }
  } else {
    goal = Eigen::Map<const Eigen::VectorXf>(store_.goal_slot(slot, t), layout_.goal_dim());
  }
  batch.CopyStep(store_, slot, t, column);
  env_.AchievedGoal(store_.obs(slot, t + 1), ag_scratch_.data());
  batch.data.r(0, column) = Reward(ag_scratch_.data(), goal.data());
  batch.module[column] = store_.module(slot);
}

void FlatReplay::Sample(int size, engine::Rng& rng, TransitionBatch& batch) const {
  IM3HRL_DEMAND(!slots_.empty(), "sampling from empty replay");
  batch.Resize(layout_.obs_dim, layout_.goal_dim(), 0, layout_.action_dim, size);
  const int steps = layout_.episode_steps;
  for (int i = 0; i < size; ++i) {
    const int slot = slots_[rng.UniformInt(slots_.size())];
    const int t = static_cast<int>(rng.UniformInt(steps));
    const bool relabel = rng.Uniform() < config_.future_p();
    const int t_future = std::min(steps, t + 1 + static_cast<int>(rng.Uniform() * (steps - t)));
    WriteTransition(slot, t, relabel, t_future, batch, i);
  }
}

void FlatReplay::SampleNew(int n, engine::Rng& rng, TransitionBatch& batch) const {
  batch.Resize(layout_.obs_dim, layout_.goal_dim(), 0, layout_.action_dim, n);
  IM3HRL_DEMAND(!new_slots_.empty(), "no new episodes");
  const int steps = layout_.episode_steps;
  for (int i = 0; i < n; ++i) {
    const int slot = new_slots_[rng.UniformInt(new_slots_.size())];
    const int t = static_cast<int>(rng.UniformInt(steps));
    const bool relabel = rng.Uniform() < config_.future_p();
    const int t_future = std::min(steps, t + 1 + static_cast<int>(rng.Uniform() * (steps - t)));
    WriteTransition(slot, t, relabel, t_future, batch, i);
  }
}

void FlatReplay::Archive(engine::StateArchive& a) {
  a.Child("store", store_);  // first: loading the slot lists checks them against it
  store_.ArchiveSlots(a, "slots", slots_);
  if (static_cast<int>(slots_.size()) > capacity_) {
    throw engine::InputError("saved replay holds " + std::to_string(slots_.size()) +
                             " episodes, more than its " + std::to_string(capacity_));
  }
  store_.ArchiveSlots(a, "new_slots", new_slots_);
}

}  // namespace im3hrl::algorithms::replay
