// algorithms/replay/episode_store.h — episodes stored once, shared by every module buffer.
// The reference copies an episode into every module buffer whose outcome changed; here a slot
// holds it once (float32) and buffers keep slot indices with reference counts. Achieved goals
// are not stored: they are a pure function of the observation (ModularGoalEnv::AchievedGoal).
// Memory grows in blocks as episodes arrive, so small runs do not reserve the full capacity.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/episode.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::replay {

class EpisodeStore {
 public:
  // `full_goals`: keep the whole goal vector of every step (flat agents pursue every module at
  // once); otherwise only the pursued module's slot.
  EpisodeStore(const engine::EnvLayout& layout, int capacity_episodes, bool full_goals = false);

  // Copies `episode` into a free slot with reference count 0; the caller retains it.
  int Add(const engine::Episode& episode);
  void Retain(int slot) {
    IM3HRL_ASSERT(modules_[slot] >= 0, "retain of free slot " << slot);
    ++references_[slot];
  }
  void Release(int slot);  // frees the slot when no buffer refers to it any more

  const float* obs(int slot, int t) const {
    IM3HRL_ASSERT(modules_[slot] >= 0, "read of free slot " << slot);
    return Data(slot) + t * obs_dim_;
  }
  const float* action(int slot, int t) const {
    return Data(slot) + action_offset_ + t * action_dim_;
  }
  // The pursued module's goal slot after step t (goal_dim of that module, zero-padded), or the
  // whole goal vector with `full_goals`.
  const float* goal_slot(int slot, int t) const {
    return Data(slot) + goal_offset_ + t * goal_width_;
  }
  int module(int slot) const { return modules_[slot]; }
  // A uniformly drawn live slot (rejection over the slots ever used; free ones are rare because
  // freed slots are reused first). Needs live_episodes() > 0.
  int SampleLiveSlot(engine::Rng& rng) const;
  int64_t episode_index(int slot) const { return episode_indices_[slot]; }
  int live_episodes() const { return live_; }
  int capacity() const { return static_cast<int>(references_.size()); }
  size_t allocated_bytes() const;

  // Everything above, bit-exact (a checkpoint): slot bookkeeping and the floats of every slot
  // ever used, in blocks of 256 episodes (StateArchive::Blocks: inline, or in files of their own
  // written only when a block changed). Loading needs a store of the same layout and capacity
  // (InputError otherwise) and replaces its contents.
  void Archive(engine::StateArchive& a);
  // Blocks written to files of their own by the saves so far (for tests and benchmarks).
  int64_t external_blocks_written() const { return block_files_.written; }
  // A list of slots (a buffer's, say) in a checkpoint; loading checks that each is a slot of this
  // store that holds an episode (so it is archived after the store itself).
  void ArchiveSlots(engine::StateArchive& a, const std::string& name,
                    std::vector<int>& slots) const;

 private:
  static constexpr int kBlockEpisodes = 256;
  const float* Data(int slot) const {
    return blocks_[slot / kBlockEpisodes].get() +
           size_t(slot % kBlockEpisodes) * floats_per_episode_;
  }
  float* MutableData(int slot);

  int steps_, obs_dim_, action_dim_, max_goal_dim_;
  bool full_goals_;
  int goal_width_;                           // floats per step of stored goal
  std::vector<int> goal_offsets_in_vector_;  // per module, within the modular goal vector
  std::vector<int> goal_dims_;
  int goal_dim_total_;
  size_t action_offset_, goal_offset_, floats_per_episode_;
  std::vector<std::unique_ptr<float[]>> blocks_;
  std::vector<int> references_;
  std::vector<int> modules_;
  std::vector<int64_t> episode_indices_;
  std::vector<int> free_;  // free slots, LIFO
  int next_unused_ = 0;    // slots beyond this were never used (their block may not exist)
  int live_ = 0;

  // The files behind the blocks when a checkpoint keeps them apart (not the store's state).
  engine::BlockFiles block_files_;
  // Checks every slot's bookkeeping after a load (a damaged file would index out of range later).
  void CheckLoadedSlots() const;
};

}  // namespace im3hrl::algorithms::replay
