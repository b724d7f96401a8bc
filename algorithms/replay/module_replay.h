// algorithms/replay/module_replay.h — module buffers, HER "future" relabeling and module
// substitution. Storage (CURIOUS, the reference code): an episode enters the buffer of every module
// whose outcome changed between its first and last step (|ag_T − ag_0| > 1e-3 in any of the
// module's goal dimensions; Stack counts only its cube part). Distractor modules share one buffer.
// A full buffer replaces a uniformly random entry. Buffers hold indices into one EpisodeStore.
// Sampling (as the reference code): a batch is split over modules with non-empty buffers in
// proportions p_j = ε/n_valid + (1−ε)·w_j/Σw (w = |LP| for CURIOUS, (1−C)|LP| for IM3HRL, uniform
// for M-UVFA), counts ⌊p_j·B⌋ with the remainder dealt round-robin. From module j's buffer a
// transition (episode uniform, t uniform) is relabeled with probability future_p = 1 − 1/(1+k):
// its module becomes j and its goal the achieved goal of j at a future step t_f ∈ [t+1, T];
// otherwise it keeps the episode's module and goal. Rewards are recomputed by the env.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/replay/episode_store.h"
#include "algorithms/replay/transition_batch.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::replay {

enum class BufferScope { kPooled, kPerWorker };
inline constexpr engine::Choice<BufferScope> kBufferScopeNames[] = {
    {"pooled", BufferScope::kPooled}, {"per_worker", BufferScope::kPerWorker}};

// Episodes one trial's store may hold: its slot tables are allocated up front, and a product of
// valid ints (transitions / steps × workers × buffers) can overflow an int.
inline constexpr int64_t kMaxStoredEpisodes = int64_t{1} << 24;

struct ReplayConfig {
  int buffer_transitions = 1000000;      // per module buffer (reference: 1e6 = 20 000 episodes)
  int replay_k = 4;                      // HER future ratio k: future_p = 1 − 1/(1 + k) = 0.8
  double change_threshold = 0.001;       // the storage rule's "outcome changed" tolerance
  bool share_distractor_buffers = true;  // the reference aliases all distractor buffers
  // "pooled": one buffer of buffer_transitions per module for all workers; "per_worker": as the
  // reference, where each of the W MPI workers keeps its own buffers (W × the capacity, pooled
  // here; at the paper's scale no episode is then ever evicted, at ~4.3 GB per 8-module trial).
  BufferScope buffer_scope = BufferScope::kPooled;

  template <typename V>
  void Visit(V& v) {
    v("buffer_transitions", buffer_transitions);
    v("buffer_scope", buffer_scope, kBufferScopeNames);
    v("replay_k", replay_k);
    v("change_threshold", change_threshold);
    v("share_distractor_buffers", share_distractor_buffers);
  }
  void Validate() const;
  double future_p() const { return 1.0 - 1.0 / (1.0 + replay_k); }
  // Episodes per module buffer for `workers` workers; ConfigError beyond kMaxStoredEpisodes.
  int EpisodesPerBuffer(int episode_steps, int workers) const;
  // buffers × per_buffer + extra as an int; ConfigError beyond kMaxStoredEpisodes.
  int StoreCapacity(int64_t buffers, int64_t per_buffer, int64_t extra) const;
};

class ModuleReplay {
 public:
  // `workers` scales a per-worker capacity; `new_episodes` bounds the episodes stored between two
  // ClearNew calls (a rollout call), which stay readable until then.
  ModuleReplay(const engine::ModularGoalEnv& env, const ReplayConfig& config, int workers,
               int new_episodes);

  // Applies the storage rule; returns how many module buffers took the episode.
  int Store(const engine::Episode& episode, engine::Rng& rng);
  // `n` HER-relabeled transitions (no module substitution) from the episodes stored since
  // ClearNew: the reference's normaliser statistics come from each rollout call's episodes.
  // An episode evicted from every buffer meanwhile stays valid: the new list holds a reference.
  void SampleNew(int n, engine::Rng& rng, TransitionBatch& batch) const;
  void ClearNew();
  bool has_new() const { return !new_slots_.empty(); }

  // Per-module sampling proportions from weights (see above); zero for modules whose buffer is
  // empty. Sums to 1 if any buffer has data.
  std::vector<double> Proportions(const std::vector<double>& weights, double epsilon) const;
  // Fills `batch` (resized to `size` columns) following `proportions`.
  void Sample(const std::vector<double>& proportions, int size, engine::Rng& rng,
              TransitionBatch& batch) const;

  // `n` real transitions (o_t, u_t, o_{t+1}) uniformly over the stored episodes and their steps,
  // into the first n columns (dynamics-model training). Returns n, or 0 if nothing is stored.
  int SampleRealTransitions(int n, engine::Rng& rng, Eigen::Ref<Eigen::MatrixXf> obs,
                            Eigen::Ref<Eigen::MatrixXf> action,
                            Eigen::Ref<Eigen::MatrixXf> next_obs) const;
  // Slots of the episodes stored since the last ClearNew (not yet replayed by any update).
  const std::vector<int>& new_slots() const { return new_slots_; }

  int buffer_of(int module) const { return buffer_of_module_[module]; }
  int buffer_size(int buffer) const { return static_cast<int>(buffers_[buffer].size()); }
  int num_buffers() const { return static_cast<int>(buffers_.size()); }
  const EpisodeStore& store() const { return store_; }

  // The buffers, the new-episode list and the store, bit-exact (a checkpoint). Loading needs a
  // replay of the same configuration (InputError otherwise).
  void Archive(engine::StateArchive& a);

 private:
  bool OutcomeChanged(const engine::Episode& episode, int module) const;
  // Writes one transition into column `column`: (slot, t), relabeled for `module` with a future
  // goal if `relabel`, else the episode's own module and goal.
  void WriteTransition(int slot, int t, bool relabel, int t_future, int module,
                       TransitionBatch& batch, int column) const;

  const engine::ModularGoalEnv& env_;
  engine::EnvLayout layout_;
  ReplayConfig config_;
  int steps_;
  int episodes_per_buffer_;
  std::vector<int> buffer_of_module_;
  std::vector<std::vector<int>> modules_of_buffer_;
  std::vector<std::vector<int>> buffers_;  // episode slots
  EpisodeStore store_;
  std::vector<int> new_slots_;  // stored since ClearNew, each holding one extra reference
  mutable std::vector<float> ag_scratch_;
};

}  // namespace im3hrl::algorithms::replay
