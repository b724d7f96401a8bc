#include "algorithms/replay/episode_store.h"

#include <algorithm>
#include <cstring>

#include "engine/check.h"

namespace im3hrl::algorithms::replay {

EpisodeStore::EpisodeStore(const engine::EnvLayout& layout, int capacity_episodes, bool full_goals)
    : steps_(layout.episode_steps),
      obs_dim_(layout.obs_dim),
      action_dim_(layout.action_dim),
      max_goal_dim_(0),
      full_goals_(full_goals),
      goal_width_(0),
      goal_dim_total_(layout.goal_dim()) {
  IM3HRL_DEMAND(capacity_episodes >= 1, "capacity " << capacity_episodes);
  for (int m = 0; m < layout.num_modules(); ++m) {
    goal_offsets_in_vector_.push_back(layout.goal_offset(m));
    goal_dims_.push_back(layout.modules[m].goal_dim);
    max_goal_dim_ = std::max(max_goal_dim_, layout.modules[m].goal_dim);
  }
  goal_width_ = full_goals_ ? goal_dim_total_ : max_goal_dim_;
  action_offset_ = size_t(steps_ + 1) * obs_dim_;
  goal_offset_ = action_offset_ + size_t(steps_) * action_dim_;
  floats_per_episode_ = goal_offset_ + size_t(steps_) * goal_width_;
  references_.assign(capacity_episodes, 0);
  modules_.assign(capacity_episodes, -1);
  episode_indices_.assign(capacity_episodes, -1);
  blocks_.resize((capacity_episodes + kBlockEpisodes - 1) / kBlockEpisodes);
}

float* EpisodeStore::MutableData(int slot) {
  std::unique_ptr<float[]>& block = blocks_[slot / kBlockEpisodes];
  if (!block) block.reset(new float[kBlockEpisodes * floats_per_episode_]);
  return block.get() + size_t(slot % kBlockEpisodes) * floats_per_episode_;
}

int EpisodeStore::Add(const engine::Episode& episode) {
  IM3HRL_DEMAND(episode.steps == steps_, "episode of " << episode.steps << " steps");
  int slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    IM3HRL_DEMAND(next_unused_ < capacity(), "episode store full (" << capacity() << ")");
    slot = next_unused_++;
  }
  float* data = MutableData(slot);
  std::memcpy(data, episode.obs.data(), sizeof(float) * (steps_ + 1) * obs_dim_);
  std::memcpy(data + action_offset_, episode.actions.data(), sizeof(float) * steps_ * action_dim_);
  const int m = episode.module;
  float* goals = data + goal_offset_;
  if (full_goals_) {
    std::copy(episode.goal.begin(), episode.goal.end(), goals);
  } else {
    std::fill(goals, goals + size_t(steps_) * goal_width_, 0.0f);
    for (int t = 0; t < steps_; ++t) {
      const float* g =
          episode.goal.data() + size_t(t) * goal_dim_total_ + goal_offsets_in_vector_[m];
      std::copy(g, g + goal_dims_[m], goals + size_t(t) * goal_width_);
    }
  }
  modules_[slot] = m;
  episode_indices_[slot] = episode.index;
  references_[slot] = 0;
  ++live_;
  return slot;
}

void EpisodeStore::Release(int slot) {
  IM3HRL_DEMAND(references_[slot] > 0, "release of unreferenced slot " << slot);
  if (--references_[slot] == 0) {
    modules_[slot] = -1;
    free_.push_back(slot);
    --live_;
  }
}

size_t EpisodeStore::allocated_bytes() const {
  size_t blocks = 0;
  for (const auto& b : blocks_) blocks += b ? 1 : 0;
  return blocks * kBlockEpisodes * floats_per_episode_ * sizeof(float);
}

int EpisodeStore::SampleLiveSlot(engine::Rng& rng) const {
  IM3HRL_DEMAND(live_ > 0, "sampling an empty episode store");
  for (;;) {
    const int slot = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(next_unused_)));
    if (modules_[slot] >= 0) return slot;
  }
}

}  // namespace im3hrl::algorithms::replay
