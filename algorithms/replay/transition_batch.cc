#include "algorithms/replay/transition_batch.h"

namespace im3hrl::algorithms::replay {

void TransitionBatch::Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim,
                             int batch) {
  data.Resize(obs_dim, goal_dim, descriptor_dim, action_dim, batch);
  module.resize(batch);
  slot.resize(batch);
  step.resize(batch);
  future_step.assign(batch, -1);
}

void TransitionBatch::CopyStep(const EpisodeStore& store, int store_slot, int t, int column) {
  const int obs_dim = static_cast<int>(data.o.rows());
  data.o.col(column) = Eigen::Map<const Eigen::VectorXf>(store.obs(store_slot, t), obs_dim);
  data.o2.col(column) = Eigen::Map<const Eigen::VectorXf>(store.obs(store_slot, t + 1), obs_dim);
  data.u.col(column) = Eigen::Map<const Eigen::VectorXf>(store.action(store_slot, t),
                                                         static_cast<int>(data.u.rows()));
  slot[column] = store_slot;
  step[column] = t;
}

}  // namespace im3hrl::algorithms::replay
