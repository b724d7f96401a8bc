// `run --mpi trials|data`: one process per MPI rank (mpirun -np K build/im3hrl run ... --mpi M).
// trials: rank r runs shard r/K of the trials into its own file, and rank 0 merges the shards
//   into the result (engine/results/result_merge.h: the datasets of the single-process run).
// data: every trial runs on all ranks together (engine/core/team.h), rank 0 writes the result and
//   the checkpoints, which every rank loads on --resume.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/team.h"
#include "engine/results/result_merge.h"
#include "engine/run/experiment_runner.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/registry.h"
#include "experiments/cli/run_checks.h"

namespace im3hrl::experiments {
namespace {

// "results/x.h5" → "results/x.rank-1-of-2.h5".
std::string RankPath(const std::string& out, int rank, int count) {
  const std::string stem = out.size() > 3 && out.compare(out.size() - 3, 3, ".h5") == 0
                               ? out.substr(0, out.size() - 3)
                               : out;
  return stem + ".rank-" + std::to_string(rank) + "-of-" + std::to_string(count) + ".h5";
}

int RunTrialsOverRanks(const RunArgs& args, engine::Team& team) {
  const bool root = team.rank() == 0;
  const engine::Registry registry = BuildRegistry();
  engine::ExperimentSpec spec;
  try {
    spec = LoadRunSpec(args, registry);
  } catch (const engine::InputError& e) {
    if (root) std::cerr << e.what() << "\n";
    return kExitBadInput;  // every rank reads the same spec and fails alike
  }
  const std::string out = args.out.empty() ? "results/" + spec.experiment.name + ".h5" : args.out;
  const int trials = static_cast<int>(engine::ExpandTrials(spec).size());
  const int shards = std::min(team.size(), trials);  // a rank beyond the trials has none
  const int verdict = root ? CheckRunOutput(args, spec, "", out) : kGoOn;
  const int agreed = AgreeOnVerdict(team, verdict);
  if (agreed != kGoOn) return agreed;
  if (root && !args.quiet) {
    std::cerr << "im3hrl run --mpi trials: " << trials << " trial(s) over " << shards
              << " rank(s) of " << team.size() << " -> " << out << "\n";
  }
  int32_t code = kExitOk;
  if (team.rank() < shards) {
    RunArgs shard = args;
    shard.mpi = MpiMode::kNone;
    shard.shard = std::to_string(team.rank()) + "/" + std::to_string(shards);
    shard.out = RankPath(out, team.rank(), shards);
    shard.force = true;  // a rank file left by an earlier attempt of this run
    shard.reuse = shard.reuse_any_build = false;
    shard.quiet = args.quiet || !root;
    if (args.threads == 0) shard.threads = 1;  // one rank per core
    code = RunCommand(shard);
  }
  const std::vector<int32_t> codes = GatherInt32(team, code);
  int32_t merged = kExitOk;
  if (root) {
    std::vector<std::string> inputs;
    for (int r = 0; r < shards; ++r) {
      inputs.push_back(RankPath(out, r, shards));
      if (codes[r] != kExitOk && merged == kExitOk) {
        std::cerr << "rank " << r << " failed (exit " << codes[r] << "); its shard is in "
                  << inputs.back() << "(.part); nothing merged\n";
        merged = codes[r];
      }
    }
    if (merged == kExitOk) {
      try {
        engine::MergeOptions options;
        options.command_line = args.command_line;
        engine::MergeResults(inputs, out, options, registry);
        for (const std::string& input : inputs) std::filesystem::remove(input);
        if (!args.quiet)
          std::cerr << "wrote " << out << " (the shards of " << shards << " ranks)\n";
      } catch (const std::exception& e) {
        std::cerr << "merging the ranks' shards into " << out << " failed: " << e.what() << "\n";
        merged = kExitFailure;
      }
    }
  }
  return GatherInt32(team, merged)[0];
}

}  // namespace

int RunMpiCommand(const RunArgs& args) {
  if (!args.shard.empty()) {
    std::cerr << "--shard with --mpi: the ranks are the shards (use one or the other)\n";
    return kExitBadInput;
  }
  std::unique_ptr<engine::Team> team;
  try {
    team = engine::StartMpiTeam(nullptr, nullptr, args.ranks_per_machine);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  team->set_memory_sharing(!args.no_shared_memory);
  if (args.mpi == MpiMode::kData) return RunCommandInTeam(args, team.get());
  return RunTrialsOverRanks(args, *team);
}

}  // namespace im3hrl::experiments
