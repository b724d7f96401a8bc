// algorithms/replay/transition_batch.h — a minibatch of replayed transitions with their provenance.
// `data` is what the learner consumes (TransitionColumns, one transition per column); the
// provenance (module trained, episode store slot, step) serves diagnostics and model-based
// relabeling.
#pragma once

#include <vector>

#include "algorithms/replay/episode_store.h"
#include "algorithms/replay/transition_columns.h"

namespace im3hrl::algorithms::replay {

struct TransitionBatch {
  TransitionColumns data;
  std::vector<int> module;  // the module each transition trains
  std::vector<int> slot;    // episode store slot
  std::vector<int> step;    // t of (o_t, u_t, o_{t+1})
  // The future step t_f ∈ [t + 1, T] whose achieved goal HER put in the goal, or −1 when the
  // transition kept its episode's goal (model-based relabeling starts from this).
  std::vector<int> future_step;

  int size() const { return data.size(); }
  void Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim, int batch);
  // Column `column`'s (o_t, u_t, o_{t+1}) and provenance from step t of the stored episode;
  // goal, descriptor, reward and module are the replay's to set.
  void CopyStep(const EpisodeStore& store, int store_slot, int t, int column);
};

}  // namespace im3hrl::algorithms::replay
