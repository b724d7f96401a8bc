// experiments/cli/registry.h — the one place that binds spec names to implementations.
#pragma once

#include "engine/spec/registry.h"

namespace im3hrl::experiments {

// Every environment type and algorithm a spec may name.
engine::Registry BuildRegistry();

}  // namespace im3hrl::experiments
