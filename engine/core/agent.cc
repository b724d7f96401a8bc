#include "engine/core/agent.h"

#include <stdexcept>

namespace im3hrl::engine {

void Agent::SaveState(hid_t /*group*/) const {
  throw std::logic_error("this agent cannot be checkpointed yet (Checkpointable() is false)");
}

void Agent::LoadState(hid_t /*group*/) {
  throw std::logic_error("this agent cannot be checkpointed yet (Checkpointable() is false)");
}

}  // namespace im3hrl::engine
