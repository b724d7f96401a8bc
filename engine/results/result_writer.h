// engine/results/result_writer.h — the result file of one run, written by one
// thread. The file is created as NAME.h5.part with every group and dataset in place, then switched
// to SWMR mode, so readers (h5py with swmr=True) can follow it while it grows and can still read it
// after a crash; its status attribute then says "running". Finish() closes it and writes a
// compact copy with the final statuses (what SWMR growth left unreclaimed is not copied), reads
// the copy back, and renames it to NAME.h5 if every trial completed (the .part is removed) or
// over NAME.h5.part with status "failed" and the error otherwise — so a NAME.h5 is always a
// complete run. The .part is never reopened for writing: readers holding it do not matter, and
// when the copy cannot be written (a full disk) the .part is left as it was, status "running".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/trial_events.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/output_lock.h"
#include "engine/results/result_schema.h"
#include "engine/results/status.h"

namespace im3hrl::engine {

inline constexpr const char* kResultFormat = "im3hrl-results";
inline constexpr int64_t kResultFormatVersion = 1;

struct TrialLayout {
  std::string method;
  std::string algorithm;
  std::string env_type;
  int64_t seed = 0;
  std::vector<ModuleInfo> modules;
  std::vector<std::string> train_metrics;
};

struct Provenance {
  std::string spec;         // the full spec after overrides
  std::string spec_source;  // the spec file as written
  std::string spec_path;
  std::string overrides;  // --set arguments, one per line
  std::string command_line;
  int64_t threads = 1;
  int64_t trial_threads = 1;  // cores each trial used (--trial-threads)
  std::string nn_backends;    // e.g. oneDNN's version, ISA and kernels; "" when not given
  std::string shard;          // "i/n" when the file holds one shard's trials (attribute "shard")
};

struct TrialOutcome {
  Status status = Status::kRunning;  // kComplete or kFailed once known
  std::string error;
  double wall_seconds = 0.0;
};

// The name readers look for while a run is in progress.
std::string PartPath(const std::string& final_path);
// The folder `path` is in: "." for a bare name, "/" for a file at the root.
std::string DirectoryOf(const std::string& path);
// Renames `from` to `to` so that a crash leaves one of the two whole: `from`'s data reaches the
// disk before the rename, the folder's new entry after it. Throws std::runtime_error naming both
// paths and the reason if the rename fails (`from` is then left in place).
void DurableRename(const std::string& from, const std::string& to);

class ResultWriter {
 public:
  // Creates `final_path`.part, holding an exclusive lock on `final_path`.lock for its lifetime:
  // a second run writing the same file fails at once (InputError) instead of corrupting it. An
  // existing .part whose writer is gone (an earlier unfinished run) is moved aside to .part.1,
  // .part.2, ... rather than overwritten.
  // `held`: the caller already holds that lock (for as long as the writer lives), as a run
  // does from before it reads its checkpoints.
  ResultWriter(const std::string& final_path, const Provenance& provenance,
               const std::vector<TrialLayout>& trials, const OutputLock* held = nullptr);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  void AppendEvaluation(int trial, const EvaluationRow& row);
  void AppendCurriculum(int trial, int64_t episode, const CurriculumState& state);
  void AppendTrain(int trial, int64_t episode, const std::vector<float>& metrics);
  void Flush();

  // Records outcomes and the run status; renames to the final path if `complete`. Throws
  // std::runtime_error (saying where the rows are) if the finished copy cannot be written.
  void Finish(const std::vector<TrialOutcome>& outcomes, bool complete,
              const std::string& run_error);

  const std::string& part_path() const { return part_path_; }
  const std::string& moved_aside() const { return moved_aside_; }  // "" if nothing was moved

 private:
  struct TrialDatasets {
    h5::Hid group;
    std::vector<h5::AppendableDataset> series;  // kTrialSeries's, by TrialSeries index
    std::vector<h5::AppendableDataset> train_metrics;
    std::string path;  // "/trials/<method>/seed_<k>"
    int modules = 0;
  };
  void MoveEarlierPartAside();
  void CreatePart();
  static void WriteRootAttributes(hid_t root, const Provenance& provenance);
  static void CreateMethodGroup(hid_t root, const TrialLayout& layout);
  static TrialDatasets CreateTrialGroup(hid_t root, const TrialLayout& layout);

  bool Close();  // whether the file's close succeeded

  std::string final_path_;
  std::string part_path_;
  std::optional<OutputLock> lock_;  // released (its file removed) after the file is closed
  std::string moved_aside_;
  std::vector<TrialLayout> layouts_;
  h5::Hid file_;
  std::vector<TrialDatasets> trials_;
  bool finished_ = false;
};

// UTC time as ISO 8601 ("2026-12-13T23:05:51Z").
std::string UtcNow();

}  // namespace im3hrl::engine
