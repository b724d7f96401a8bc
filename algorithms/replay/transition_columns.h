// algorithms/replay/transition_columns.h — replayed transitions as matrices, one per column.
// o, o2 (obs × n), g (goal × n: the modular goal vector, or the whole flat goal), descriptor
// (descriptor × n: one-hot module, 0 rows for flat agents), u (action × n, as stored: in
// [−max_u, max_u]), r (1 × n). Raw values: whoever learns from them clips and normalises. The
// replay fills these; the DDPG learner consumes them.
#pragma once

#include <Eigen/Core>

namespace im3hrl::algorithms::replay {

struct TransitionColumns {
  Eigen::MatrixXf o, o2, g, descriptor, u, r;

  // Eigen keeps the allocation when the size does not change: no allocation per update.
  void Resize(int obs_dim, int goal_dim, int descriptor_dim, int action_dim, int n) {
    o.resize(obs_dim, n);
    o2.resize(obs_dim, n);
    g.resize(goal_dim, n);
    descriptor.resize(descriptor_dim, n);
    u.resize(action_dim, n);
    r.resize(1, n);
  }
  int size() const { return static_cast<int>(r.cols()); }
};

}  // namespace im3hrl::algorithms::replay
