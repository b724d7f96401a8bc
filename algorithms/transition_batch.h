// algorithms/transition_batch.h — a minibatch of transitions as the learners consume it.
// Matrices are (features × batch), column-major: column i is transition i. The goal is the
// modular goal vector (zeros outside the slot of `module[i]`), `descriptor` its one-hot module.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace im3hrl::algorithms {

struct TransitionBatch {
  Eigen::MatrixXf obs;         // o_t
  Eigen::MatrixXf next_obs;    // o_{t+1}
  Eigen::MatrixXf goal;        // g (modular vector)
  Eigen::MatrixXf descriptor;  // one-hot module (N rows; 0 rows for flat agents)
  Eigen::MatrixXf actions;     // u_t
  Eigen::RowVectorXf rewards;  // r(ag_{t+1}, g) in {-1, 0}
  std::vector<int> module;     // the module each transition trains
  std::vector<int> slot;       // episode store slot and step, for model-based relabeling
  std::vector<int> step;

  int size() const { return static_cast<int>(rewards.size()); }
  void Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim, int batch);
};

}  // namespace im3hrl::algorithms
