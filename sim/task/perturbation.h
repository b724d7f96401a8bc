// sim/task/perturbation.h — a sensor perturbation: from a given training episode on, the perceived
// position of one object is shifted (the paper shifts cube 2 by 0.05 at episode 250 000).
// Only observations change; the simulated world does not.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/visit.h"

namespace im3hrl::sim::task {

struct PerturbationConfig {
  int64_t at_episode = 0;     // training episode from which the shift applies
  std::string object;         // what is perceived shifted (names are env-specific)
  std::vector<double> shift;  // metres, world frame

  template <typename V>
  void Visit(V& v) {
    v("at_episode", at_episode, engine::kRequired);
    v("object", object, engine::kRequired);
    v("shift", shift, engine::kRequired);
  }
  void Validate() const;
  bool ActiveAt(int64_t training_episode) const { return training_episode >= at_episode; }
};

}  // namespace im3hrl::sim::task
