// experiments/cli/commands.h — the subcommands of the im3hrl program.
// Each returns the process exit code: 0 ok, 2 bad input, 1 runtime failure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exit_codes.h"

namespace im3hrl::engine {
class Team;
}

namespace im3hrl::experiments {

using engine::kExitBadInput;
using engine::kExitFailure;
using engine::kExitOk;

// --mpi: none, the trials shared out over the ranks, or each trial's workers over them.
enum class MpiMode { kNone, kTrials, kData };

struct RunArgs {
  std::string spec;
  std::string out;  // default: results/<experiment name>.h5
  std::vector<std::string> set;
  std::vector<std::string> methods;
  std::vector<int64_t> seeds;
  int threads = 0;  // 0: one per core (per trial_threads cores), at most one per trial
  int trial_threads = 1;
  bool quiet = false;
  bool force = false;             // replace an existing complete result file
  bool reuse = false;             // keep an existing file that this build made from the same spec
  bool reuse_any_build = false;   // ... that any build made from the same spec
  std::string shard;              // "i/n": run only every n-th trial from the i-th ("": all)
  int checkpoint_every = -1;      // epochs between checkpoints (0: none; -1: the spec's default)
  bool resume = false;            // continue trials from their checkpoints
  MpiMode mpi = MpiMode::kNone;   // --mpi trials|data (under mpirun)
  bool no_shared_memory = false;  // data mode: messages even between ranks on one machine
  int ranks_per_machine = 0;      // data mode: consecutive ranks posing as one machine (0: MPI's)
  std::string command_line;
};

struct MergeArgs {
  std::vector<std::string> inputs;
  std::string out;
  bool force = false;
  bool any_build = false;
  std::vector<std::string> methods;  // keep only these (empty: all)
  std::vector<int64_t> seeds;
  std::string command_line;
};

int RunCommand(const RunArgs& args);
// RunCommand for one process of MPI's data-parallel mode (`team`; null: this process alone).
int RunCommandInTeam(const RunArgs& args, engine::Team* team);
// `run --mpi trials|data` (experiments/cli/mpi_run.cc): starts MPI, runs, finalises.
int RunMpiCommand(const RunArgs& args);
// engine/results/result_merge.h; the output is checked as run's --out is (only a result is
// replaced).
int MergeCommand(const MergeArgs& args);
int ValidateCommand(const RunArgs& args, bool print_spec);
int InspectCommand(const std::string& path);
// `EVAL <module> success=<rate> episodes=<n> trial=<method>/seed_<k>` for the last evaluation of
// every trial, then per method `EVAL <module> success=<mean over seeds> episodes=<total>
// method=<method> seeds=<count>`.
int EvaluateCommand(const std::string& path);
int VersionCommand();

}  // namespace im3hrl::experiments
