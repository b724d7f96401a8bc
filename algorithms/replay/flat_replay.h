// algorithms/replay/flat_replay.h — one buffer for a flat goal-conditioned agent (HER+DDPG
// baseline). Every episode is stored (sequential fill, then a uniformly random entry is replaced).
// HER "future" relabeling replaces the whole goal vector by every module's achieved goal at a
// future step. The flat reward: "all" — 0 only when every module's own constraint holds (the IM3HRL
// paper's description); "concatenated" — the reference's −[‖concat_i ag_i − g‖ > ε].
#pragma once

#include <vector>

#include "algorithms/replay/episode_store.h"
#include "algorithms/replay/module_replay.h"
#include "algorithms/replay/transition_batch.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::replay {

enum class FlatReward { kAll, kConcatenated };

class FlatReplay {
 public:
  // `workers` and `new_episodes` as for ModuleReplay; `threshold_m` for kConcatenated.
  FlatReplay(const engine::ModularGoalEnv& env, const ReplayConfig& config, int workers,
             int new_episodes, FlatReward reward, double threshold_m);

  void Store(const engine::Episode& episode, engine::Rng& rng);
  void Sample(int size, engine::Rng& rng, TransitionBatch& batch) const;
  // `n` HER-relabeled transitions from the episodes stored since ClearNew (normaliser
  // statistics, as the reference computes them from each rollout call's episodes).
  void SampleNew(int n, engine::Rng& rng, TransitionBatch& batch) const;
  void ClearNew();
  // Slots, new-episode list and store, bit-exact (a checkpoint); loading needs the same capacity.
  void Archive(engine::StateArchive& a);
  bool has_new() const { return !new_slots_.empty(); }
  // Flat reward of an achieved-goal vector against a whole goal vector.
  float Reward(const float* ag, const float* goal) const;
  int size() const { return static_cast<int>(slots_.size()); }

 private:
  void WriteTransition(int slot, int t, bool relabel, int t_future, TransitionBatch& batch,
                       int column) const;

  const engine::ModularGoalEnv& env_;
  engine::EnvLayout layout_;
  ReplayConfig config_;
  FlatReward reward_;
  double threshold_m_;
  int capacity_;
  EpisodeStore store_;
  std::vector<int> slots_;
  std::vector<int> new_slots_;
  mutable std::vector<float> ag_scratch_;
};

}  // namespace im3hrl::algorithms::replay
