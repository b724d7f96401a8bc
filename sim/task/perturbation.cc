#include "sim/task/perturbation.h"

#include "engine/core/check.h"

namespace im3hrl::sim::task {

void PerturbationConfig::Validate() const {
  engine::Require(at_episode >= 0, "at_episode", at_episode, "must be at least 0");
  engine::Require(shift.size() == 3, "shift", shift.size(),
                  "must have 3 components (x, y, z in metres)");
}

}  // namespace im3hrl::sim::task
