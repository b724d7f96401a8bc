#include "algorithms/learners/exploration.h"

#include <algorithm>

namespace im3hrl::algorithms::learners {

void AddExplorationNoise(double noise_eps, double random_eps, double max_u, engine::Rng& rng,
                         float* action, int action_dim) {
  for (int i = 0; i < action_dim; ++i) {
    const double noisy = action[i] + rng.Normal(0.0, noise_eps * max_u);
    action[i] = static_cast<float>(std::clamp(noisy, -max_u, max_u));
  }
  const bool random_action = rng.Bernoulli(random_eps);
  for (int i = 0; i < action_dim; ++i) {
    const double u = rng.Uniform(-max_u, max_u);
    if (random_action) action[i] = static_cast<float>(u);
  }
}

}  // namespace im3hrl::algorithms::learners
