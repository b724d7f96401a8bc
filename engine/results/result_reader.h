// engine/results/result_reader.h — reads a result file back (for `inspect`, `evaluate` and tests).
// Opens finished files normally and unfinished ones (a run in progress, or killed) in SWMR
// read mode, which is how their data stays readable; `opened_while_incomplete` says which.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/results/status.h"

namespace im3hrl::engine {

struct TrialResults {
  std::string method;
  std::string algorithm;
  int64_t seed = 0;
  Status status = Status::kRunning;
  std::string error;
  double wall_seconds = 0.0;
  std::vector<std::string> modules;
  std::vector<int> achievable;
  std::vector<int64_t> eval_episode;
  std::vector<float> eval_success;  // rows × modules
  std::vector<int> eval_episodes;   // rows × modules
  std::vector<float> eval_success_achievable;
  int64_t curriculum_rows = 0;
  int64_t train_rows = 0;
};

struct RunResults {
  std::string path;
  std::string format;
  int64_t format_version = 0;
  Status status = Status::kRunning;
  std::string error;
  std::string started;
  std::string finished;
  std::string git_commit;
  std::string git_state;
  std::string build;
  std::string spec;
  std::string spec_path;
  std::string shard;        // "i/n" for a file of `run --shard i/n`, "" for a whole run
  std::string merged_from;  // `merge`'s inputs, one per line ("" if not a merge)
  bool opened_while_incomplete = false;
  std::vector<TrialResults> trials;
};

// Throws InputError if the file cannot be opened or is not an im3hrl result file.
RunResults ReadResults(const std::string& path);

// ReadResults, first tried in a forked child: HDF5 1.10 itself can crash on some corrupt files
// (a heap overflow in H5HG_read when a global-heap object's size is corrupt, found by fuzzing),
// and a crash must end in exit 2 with a message, not a signal. For the CLI's single-threaded
// reads (inspect, evaluate, --out checks); a good file costs a second read (small), a refused
// one is read once: the child passes its message back. The child gets 30 s: some corrupt files
// keep HDF5 busy for minutes (also found by fuzzing).
RunResults ReadResultsIsolated(const std::string& path);

}  // namespace im3hrl::engine
