// engine/run/trial_checkpoint.h — one trial's checkpoint file (`run --checkpoint-every K`): who it
// belongs to (effective spec, build, method, seed), the loop's TrialProgress, every row the trial
// has reported so far (so a resumed run writes them again into its fresh .part) and the agent's
// state (Agent::SaveState); a finished trial's file holds its rows and wall time only. Written
// as PATH.tmp and renamed, so a kill leaves the previous checkpoint intact. Resuming from it
// continues bit-identically (TrialProgress, the agents' counter-indexed streams).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/agent.h"
#include "engine/results/hdf5_archive.h"
#include "engine/run/trial_runner.h"

namespace im3hrl::engine {

// Everything a trial reported to its observer, in order within each series.
struct TrialRows {
  std::vector<EvaluationRow> evaluations;
  std::vector<std::pair<int64_t, CurriculumState>> curriculum;
  std::vector<std::pair<int64_t, std::vector<float>>> train;
};

// A checkpoint's root attribute kExternalBlocksDirAttribute (engine/results/hdf5_archive.h) names
// the folder, relative to the checkpoint's, where the agent's large blocks are kept as files of
// their own, written only when they change: `<checkpoint without .h5>.store` beside the
// checkpoint. Its root attribute content_digest holds engine::ContentDigest of the rest, and
// each block link a <link>_digest of its floats.

struct CheckpointIdentity {
  std::string spec;   // the effective spec
  std::string build;  // BuildFingerprint()
  std::string method;
  int64_t seed = 0;
  std::string nn_backends;  // the networks' libraries and kernels here (RunOptions::nn_backends)
};

struct TrialCheckpoint {
  TrialProgress progress;
  TrialRows rows;
  bool complete = false;
  double wall_seconds = 0;  // the trial's so far, earlier attempts' included
};

// `agent` is saved unless the trial is complete (then it may be null).
void WriteTrialCheckpoint(const std::string& path, const CheckpointIdentity& identity,
                          const TrialCheckpoint& checkpoint, Agent* agent);

// Reads a checkpoint written for `identity` (InputError naming the file and the mismatch
// otherwise: another spec, build, method or seed) and, unless it is complete, loads the agent.
TrialCheckpoint ReadTrialCheckpoint(const std::string& path, const CheckpointIdentity& identity,
                                    Agent* agent);

// "" if `path` is a checkpoint of `identity` that reads back exactly as it was written (its
// content digest and each linked block file's digest match), else the whole message (the
// file and what failed). Runs in a forked child, so a file that crashes libhdf5 is refused
// too. For checking every trial before a resumed run restores any state.
std::string CheckpointRefusal(const std::string& path, const CheckpointIdentity& identity);

// Where a checkpoint stands, from its attributes alone: the epoch its trial continues from, or
// -1 if the trial had finished. Throws InputError for a file that is not a checkpoint.
int CheckpointNextEpoch(const std::string& path);

}  // namespace im3hrl::engine
