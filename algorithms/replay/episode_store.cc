#include "algorithms/replay/episode_store.h"

#include <algorithm>
#include <string>
#include <vector>

#include "engine/core/check.h"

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
  block_files_.Resize(blocks_.size());
}

float* EpisodeStore::MutableData(int slot) {
  block_files_.changed[slot / kBlockEpisodes] = 1;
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

void EpisodeStore::Archive(engine::StateArchive& a) {
  int64_t capacity_saved = capacity(), floats_saved = static_cast<int64_t>(floats_per_episode_);
  a.Value("capacity", capacity_saved);
  a.Value("floats_per_episode", floats_saved);
  if (capacity_saved != capacity() || floats_saved != static_cast<int64_t>(floats_per_episode_)) {
    throw engine::InputError("saved episode store holds " + std::to_string(capacity_saved) +
                             " episodes of " + std::to_string(floats_saved) + " floats; this one " +
                             std::to_string(capacity()) + " of " +
                             std::to_string(floats_per_episode_));
  }
  int64_t next = next_unused_, live = live_;
  a.Value("next_unused", next);
  a.Value("live", live);
  if (next < 0 || next > capacity() || live < 0 || live > next) {
    throw engine::InputError("saved episode store counts are inconsistent");
  }
  a.List("references", references_, capacity());
  a.List("modules", modules_, capacity());
  a.List("free", free_);
  a.List("episode_indices", episode_indices_);
  if (a.loading()) {
    if (static_cast<int>(episode_indices_.size()) != capacity()) {
      throw engine::InputError("saved episode_indices has the wrong size");
    }
    next_unused_ = static_cast<int>(next);
    live_ = static_cast<int>(live);
    CheckLoadedSlots();
    for (auto& block : blocks_) block.reset();
  }
  const int used_blocks = (next_unused_ + kBlockEpisodes - 1) / kBlockEpisodes;
  std::vector<float*> data(used_blocks);
  std::vector<size_t> sizes(used_blocks);
  for (int b = 0; b < used_blocks; ++b) {
    const int episodes = std::min(kBlockEpisodes, next_unused_ - b * kBlockEpisodes);
    data[b] = a.loading() ? MutableData(b * kBlockEpisodes) : blocks_[b].get();
    sizes[b] = size_t(episodes) * floats_per_episode_;
  }
  a.Blocks("block", data, sizes, block_files_);
}

// Every used slot is either live (a module, references >= 0) or free (module -1, listed in free_
// exactly once); slots never used are empty.
void EpisodeStore::CheckLoadedSlots() const {
  const int n_modules = static_cast<int>(goal_dims_.size());
  std::vector<char> listed(capacity(), 0);
  for (int slot : free_) {
    if (slot < 0 || slot >= next_unused_ || listed[slot] || modules_[slot] != -1) {
      throw engine::InputError("saved episode store lists slot " + std::to_string(slot) +
                               " as free wrongly");
    }
    listed[slot] = 1;
  }
  int counted = 0;
  for (int slot = 0; slot < capacity(); ++slot) {
    const int m = modules_[slot];
    const bool used = slot < next_unused_;
    if (m < -1 || m >= n_modules || references_[slot] < 0 || (!used && m != -1) ||
        (used && m == -1 && !listed[slot]) || (m == -1 && references_[slot] != 0)) {
      throw engine::InputError("saved episode store slot " + std::to_string(slot) +
                               " is inconsistent (module " + std::to_string(m) + ", references " +
                               std::to_string(references_[slot]) + ")");
    }
    counted += m >= 0 ? 1 : 0;
  }
  if (counted != live_) throw engine::InputError("saved episode store counts are inconsistent");
}

void EpisodeStore::ArchiveSlots(engine::StateArchive& a, const std::string& name,
                                std::vector<int>& slots) const {
  a.List(name, slots);
  if (!a.loading()) return;
  for (int slot : slots) {
    if (slot < 0 || slot >= capacity()) {
      throw engine::InputError("saved " + name + " names slot " + std::to_string(slot) + " of " +
                               std::to_string(capacity()));
    }
    if (modules_[slot] < 0) {
      throw engine::InputError("saved " + name + " names the free store slot " +
                               std::to_string(slot));
    }
  }
}

}  // namespace im3hrl::algorithms::replay
