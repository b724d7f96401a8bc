#include "algorithms/transition_batch.h"

namespace im3hrl::algorithms {

void TransitionBatch::Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim,
                             int batch) {
  // Eigen keeps the allocation when the size does not change: no allocation per update.
  data.Resize(DdpgDims{obs_dim, descriptor_dim, goal_dim, action_dim}, batch);
  module.resize(batch);
  slot.resize(batch);
  step.resize(batch);
}

}  // namespace im3hrl::algorithms
