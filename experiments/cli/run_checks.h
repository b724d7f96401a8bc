// experiments/cli/run_checks.h — what `run` decides before it starts, shared by the single-process
// command (commands.cc) and the MPI one (mpi_run.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/team.h"
#include "engine/spec/registry.h"
#include "engine/spec/spec.h"
#include "experiments/cli/commands.h"

namespace im3hrl::experiments {

// The spec of `args` (its file, --set, --method, --seed), preflighted; throws InputError.
engine::ExperimentSpec LoadRunSpec(const RunArgs& args, const engine::Registry& registry);

// CheckRunOutput's "no objection".
inline constexpr int kGoOn = -1;
// Whether a run may go on writing `out_path` (kGoOn), or the exit code it stops with: an
// existing result (kExitBadInput, unless --force), or one already up to date with --reuse or
// --reuse-any-build (kExitOk). Says why on stderr.
int CheckRunOutput(const RunArgs& args, const engine::ExperimentSpec& spec,
                   const std::string& shard, const std::string& out_path);

// Every rank's `mine`, in rank order, on every rank (exit codes, verdicts).
std::vector<int32_t> GatherInt32(engine::Team& team, int32_t mine);

// Every rank's verdict; kGoOn only if all say so, else the first objection in rank order, so
// every rank stops alike.
int AgreeOnVerdict(engine::Team& team, int verdict);

}  // namespace im3hrl::experiments
