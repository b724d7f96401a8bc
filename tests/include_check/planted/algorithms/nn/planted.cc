// Planted: toml++ stays in the engine's spec code; and nn/ may not include learners/.
#include <toml++/toml.hpp>
#include "algorithms/learners/ddpg.h"
#include "algorithms/nn/mlp.h"
