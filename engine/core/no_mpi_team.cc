// A build without MPI: --mpi is refused with the reason.
#include <memory>
#include <string>

#include "engine/core/check.h"
#include "engine/core/team.h"

namespace im3hrl::engine {

bool HaveMpi() { return false; }

std::string MpiLibrary() { return "none"; }

std::unique_ptr<Team> StartMpiTeam(int* /*argc*/, char*** /*argv*/, int /*ranks_per_machine*/) {
  throw InputError(
      "--mpi: this build has no MPI (install libopenmpi-dev and openmpi-bin, then reconfigure)");
}

}  // namespace im3hrl::engine
