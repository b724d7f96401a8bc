// algorithms/replay/episode_store.h — episodes stored once, shared by every module buffer.
// The reference copies an episode into every module buffer whose outcome changed; here a slot
// holds it once (float32) and buffers keep slot indices with reference counts. Achieved goals
// are not stored: they are a pure function of the observation (ModularGoalEnv::AchievedGoal).
// Memory grows in blocks as episodes arrive, so small runs do not reserve the full capacity.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/episode.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"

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

  // Everything above, bit-exact, into an HDF5 group: slot bookkeeping and the floats of every
  // slot ever used, one dataset per block of 256 episodes (a checkpoint). Load needs a store of
  // the same layout and capacity (InputError otherwise) and replaces its contents.
  // Incremental saves: if the group's file names a folder in its root attribute
  // engine::kExternalBlocksDirAttribute (a trial checkpoint does), each block's floats go to a
  // file of their own
  // there, written only when the block changed since the last save (a new file then), and the
  // group links to them (HDF5 external links, which Load follows). A file a newer save replaced
  // is removed at the save after that one, when the checkpoint that used it has been replaced
  // whole; files of no saved checkpoint (an interrupted save) at this store's first save.
  void Save(hid_t group) const;
  void Load(hid_t group);
  // Blocks written to files of their own by the saves so far (for tests and benchmarks).
  int64_t external_blocks_written() const { return external_blocks_written_; }
  // A saved list of slots (a buffer's, say), each checked to be a slot of this store that holds
  // an episode: read after Load.
  std::vector<int> ReadSlots(hid_t group, const std::string& name) const;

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

  // Incremental saves' bookkeeping (not the store's state, hence mutable): per block the file
  // holding its last saved floats ("" none) and whether it changed since; files the last save
  // replaced; whether this store has swept its folder yet.
  void SaveExternalBlocks(hid_t group, const std::string& dir) const;
  mutable std::vector<std::string> block_files_;
  mutable std::vector<char> block_changed_;
  mutable std::vector<std::string> replaced_files_;
  mutable bool swept_ = false;
  mutable int64_t save_generation_ = 0;
  mutable int64_t external_blocks_written_ = 0;
};

}  // namespace im3hrl::algorithms::replay
