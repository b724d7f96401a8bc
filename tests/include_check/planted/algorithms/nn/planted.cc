// Planted: toml++ stays in the engine's spec code, HDF5 in the engine's results and run code;
// and nn/ may not include learners/.
#include <hdf5.h>

#include <toml++/toml.hpp>

#include "algorithms/learners/ddpg.h"
#include "algorithms/nn/mlp.h"
