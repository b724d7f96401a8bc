#include "algorithms/transition_batch.h"

namespace im3hrl::algorithms {

void TransitionBatch::Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim,
                             int batch) {
  // Eigen's resize keeps the allocation when the size does not change: no allocation per update.
  obs.resize(obs_dim, batch);
  next_obs.resize(obs_dim, batch);
  goal.resize(goal_dim, batch);
  descriptor.resize(descriptor_dim, batch);
  actions.resize(action_dim, batch);
  rewards.resize(batch);
  module.resize(batch);
  slot.resize(batch);
  step.resize(batch);
}

}  // namespace im3hrl::algorithms
