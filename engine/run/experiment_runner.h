// engine/run/experiment_runner.h — runs every trial of a spec and writes one result file.
// Trials (method × seed) run one per thread, each on trial_threads cores, and hand their rows
// to the calling thread, the only one that touches the HDF5 file. A trial's numbers depend only
// on its seed and spec, so the datasets are bit-identical whatever `threads` and `trial_threads`
// are.
#pragma once

#include <atomic>
#include <ostream>
#include <string>
#include <vector>

#include "engine/results/result_writer.h"
#include "engine/run/checkpoint_dir.h"
#include "engine/spec/spec.h"

namespace im3hrl::engine {

class Team;

class Registry;  // engine/spec/registry.h

struct RunOptions {
  std::string out_path;  // the final NAME.h5
  int threads = 1;
  // Cores each trial may use (OpenMP, AgentContext::threads); results do not depend on it.
  int trial_threads = 1;
  // Run only the trials t (in ExpandTrials order) with t % shard_count == shard_index.
  int shard_index = 0;
  int shard_count = 1;
  std::string command_line;
  std::string nn_backends;  // the compute libraries the networks may use (recorded, not acted on)
  bool live_progress = false;               // a redrawn terminal line instead of log lines
  std::ostream* log = nullptr;              // progress output (null: silent)
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT) to stop the run early
  // Every this many epochs each trial saves a checkpoint under CheckpointDir(out_path) (0: off);
  // every algorithm of the spec must be checkpointable (InputError otherwise).
  int checkpoint_every = 0;
  // Trials with a checkpoint there continue from it (a finished one is only written again);
  // checkpoints of another spec or build are refused (InputError) before anything is written.
  bool resume = false;
  // MPI's data-parallel mode: every trial runs on all of the team's processes together (its
  // workers shared out, engine/core/team.h), one trial at a time (`threads` must be 1); only rank 0
  // writes the result file and the checkpoints (every rank reads them to resume: a shared
  // folder). Null: this process alone.
  Team* team = nullptr;
};

// The checkpoint interval of a run that does not choose one: every kDefaultCheckpointEvery epochs
// for a spec with a method of at least kLongSpecEpochs epochs whose algorithms can all be
// checkpointed (a paper-scale CURIOUS checkpoint takes ~5 s, ~0.2 % of 10 of its epochs), else
// 0 (none: a short run is cheaper to redo than to checkpoint).
inline constexpr int kDefaultCheckpointEvery = 10;
inline constexpr int kLongSpecEpochs = 100;
int DefaultCheckpointEvery(const ExperimentSpec& spec, const Registry& registry);

struct RunSummary {
  bool complete = false;
  std::string path;  // the file as left on disk (NAME.h5 if complete, NAME.h5.part otherwise)
  std::vector<TrialOutcome> outcomes;
  std::string error;  // the run's first error ("" if complete), as recorded in the file
};

// The trials of shard `index` of `count`: every count-th of ExpandTrials(spec), from `index`.
std::vector<Trial> ShardTrials(const ExperimentSpec& spec, int index, int count);
// "i/n" for a shard, "" for the whole run (count 1): the file's "shard" attribute.
std::string ShardName(int index, int count);

// Builds each method's env once to learn its layout (modules, dims) before the file is created.
std::vector<TrialLayout> TrialLayouts(const ExperimentSpec& spec, const Registry& registry);

RunSummary RunExperiment(const ExperimentSpec& spec, const Registry& registry,
                         const RunOptions& options);

}  // namespace im3hrl::engine
