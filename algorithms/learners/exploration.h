// algorithms/learners/exploration.h — the reference's behaviour-policy noise (get_actions, §5):
// u + N(0, (noise_eps·max_u)²), clipped to ±max_u, then with probability random_eps a uniform
// random action. The uniform draws are made whether or not they are used; the normal draws
// (polar rejection) vary in number, which is harmless: streams are per episode.
#pragma once

#include "engine/core/rng.h"

namespace im3hrl::algorithms::learners {

void AddExplorationNoise(double noise_eps, double random_eps, double max_u, engine::Rng& rng,
                         float* action, int action_dim);

}  // namespace im3hrl::algorithms::learners
