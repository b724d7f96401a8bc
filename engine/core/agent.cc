#include "engine/core/agent.h"

#include <stdexcept>

namespace im3hrl::engine {

void Agent::ArchiveState(StateArchive& /*archive*/) {
  throw std::logic_error("this agent cannot be checkpointed (its registry entry says so)");
}

}  // namespace im3hrl::engine
