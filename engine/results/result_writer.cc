#include "engine/results/result_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <set>
#include <stdexcept>

#include "engine/core/build_info.h"
#include "engine/core/check.h"

namespace im3hrl::engine {
namespace {

bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

void FsyncPath(const std::string& path, int flags) {
  const int fd = open(path.c_str(), flags);
  if (fd >= 0) {
    fsync(fd);
    close(fd);
  }
}

void WriteModules(hid_t parent, const std::vector<ModuleInfo>& modules) {
  h5::Hid group = h5::CreateGroup(parent, "modules");
  std::vector<std::string> names;
  std::vector<int32_t> goal_dims, achievable;
  for (const ModuleInfo& m : modules) {
    names.push_back(m.name);
    goal_dims.push_back(m.goal_dim);
    achievable.push_back(m.achievable ? 1 : 0);
  }
  h5::WriteStrings(group.get(), "name", names);
  h5::WriteInts(group.get(), "goal_dim", goal_dims);
  h5::WriteInts(group.get(), "achievable", achievable);
}

}  // namespace

std::string PartPath(const std::string& final_path) { return final_path + ".part"; }

std::string DirectoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

void DurableRename(const std::string& from, const std::string& to) {
  FsyncPath(from, O_RDONLY);
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + from + " to " + to + ": " + std::strerror(errno));
  }
  FsyncPath(DirectoryOf(to), O_RDONLY | O_DIRECTORY);
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

// A .part left by an earlier run that did not finish: kept, under the first free .part.N.
void ResultWriter::MoveEarlierPartAside() {
  if (FileExists(part_path_)) {
    for (int k = 1;; ++k) {
      const std::string aside = part_path_ + "." + std::to_string(k);
      if (!FileExists(aside)) {
        if (std::rename(part_path_.c_str(), aside.c_str()) != 0) {
          throw std::runtime_error("cannot move the earlier " + part_path_ +
                                   " aside: " + std::strerror(errno));
        }
        moved_aside_ = aside;
        break;
      }
    }
  }
}

void ResultWriter::CreatePart() {
  h5::Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // SWMR needs the latest file format.
  h5::Check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "libver");
  file_ = h5::Hid(H5Fcreate(part_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file_) {
    throw std::runtime_error("cannot create result file " + part_path_ + h5::LastOsReason());
  }
}

// What the run is (spec, overrides, command line) and what ran it (build, libraries, machine).
void ResultWriter::WriteRootAttributes(hid_t root, const Provenance& provenance) {
  const BuildInfo& build = GetBuildInfo();
  h5::WriteAttribute(root, "format", std::string(kResultFormat));
  h5::WriteAttribute(root, "format_version", kResultFormatVersion);
  h5::WriteAttribute(root, "status", std::string(StatusName(Status::kRunning)));
  h5::WriteAttribute(root, "error", std::string());
  h5::WriteAttribute(root, "spec", provenance.spec);
  h5::WriteAttribute(root, "spec_source", provenance.spec_source);
  h5::WriteAttribute(root, "spec_path", provenance.spec_path);
  h5::WriteAttribute(root, "overrides", provenance.overrides);
  h5::WriteAttribute(root, "command_line", provenance.command_line);
  h5::WriteAttribute(root, "threads", provenance.threads);
  h5::WriteAttribute(root, "trial_threads", provenance.trial_threads);
  if (!provenance.shard.empty()) h5::WriteAttribute(root, "shard", provenance.shard);
  h5::WriteAttribute(root, "git_commit", std::string(build.git_commit));
  h5::WriteAttribute(root, "git_state", std::string(build.git_state));
  h5::WriteAttribute(root, "build", BuildFingerprint());
  h5::WriteAttribute(root, "compiler", std::string(build.compiler));
  h5::WriteAttribute(root, "flags", std::string(build.flags));
  h5::WriteAttribute(root, "isa", std::string(build.isa));
  h5::WriteAttribute(root, "eigen_version", std::string(build.eigen_version));
  h5::WriteAttribute(root, "simbody_version", std::string(build.simbody_version));
  h5::WriteAttribute(root, "hdf5_version", RuntimeHdf5Version());
  h5::WriteAttribute(root, "glibc_version", GlibcVersion());
  h5::WriteAttribute(root, "host", HostName());
  h5::WriteAttribute(root, "cpu", CpuModel());
  h5::WriteAttribute(root, "nn_backends", provenance.nn_backends);
  h5::WriteAttribute(root, "started", UtcNow());
  h5::WriteAttribute(root, "finished", std::string());
}

void ResultWriter::CreateMethodGroup(hid_t root, const TrialLayout& layout) {
  h5::Hid method_group = h5::CreateGroup(root, "/trials/" + layout.method);
  h5::WriteAttribute(method_group.get(), "algorithm", layout.algorithm);
  h5::WriteAttribute(method_group.get(), "env_type", layout.env_type);
  WriteModules(method_group.get(), layout.modules);
}

// A trial's group with its attributes and every dataset in place, empty (SWMR cannot add any).
ResultWriter::TrialDatasets ResultWriter::CreateTrialGroup(hid_t root, const TrialLayout& layout) {
  const std::string method_path = "/trials/" + layout.method;
  TrialDatasets d;
  d.path = method_path + "/seed_" + std::to_string(layout.seed);
  d.modules = static_cast<int>(layout.modules.size());
  d.group = h5::CreateGroup(root, d.path);
  const hid_t g = d.group.get();
  h5::WriteAttribute(g, "method", layout.method);
  h5::WriteAttribute(g, "algorithm", layout.algorithm);
  h5::WriteAttribute(g, "seed", layout.seed);
  h5::WriteAttribute(g, "status", std::string(StatusName(Status::kRunning)));
  h5::WriteAttribute(g, "error", std::string());
  h5::WriteAttribute(g, "wall_seconds", 0.0);
  using h5::AppendableDataset;
  using h5::ElementType;
  h5::Hid eval = h5::CreateGroup(g, "eval");
  d.eval_episode = AppendableDataset(eval.get(), "episode", ElementType::kInt64, 0);
  d.eval_epoch = AppendableDataset(eval.get(), "epoch", ElementType::kInt32, 0);
  d.eval_env_steps = AppendableDataset(eval.get(), "env_steps", ElementType::kInt64, 0);
  d.eval_success = AppendableDataset(eval.get(), "success", ElementType::kFloat32, d.modules);
  d.eval_episodes = AppendableDataset(eval.get(), "episodes", ElementType::kInt32, d.modules);
  d.eval_achievable = AppendableDataset(eval.get(), "success_achievable", ElementType::kFloat32, 0);
  h5::Hid curriculum = h5::CreateGroup(g, "curriculum");
  d.curriculum_episode = AppendableDataset(curriculum.get(), "episode", ElementType::kInt64, 0);
  d.curriculum_c = AppendableDataset(curriculum.get(), "C", ElementType::kFloat32, d.modules);
  d.curriculum_lp = AppendableDataset(curriculum.get(), "LP", ElementType::kFloat32, d.modules);
  d.curriculum_p = AppendableDataset(curriculum.get(), "p", ElementType::kFloat32, d.modules);
  h5::Hid train = h5::CreateGroup(g, "train");
  d.train_episode = AppendableDataset(train.get(), "episode", ElementType::kInt64, 0);
  for (const std::string& metric : layout.train_metrics) {
    d.train_metrics.emplace_back(train.get(), metric, ElementType::kFloat32, 0);
  }
  return d;
}

ResultWriter::ResultWriter(const std::string& final_path, const Provenance& provenance,
                           const std::vector<TrialLayout>& trials)
    : final_path_(final_path),
      part_path_(PartPath(final_path)),
      lock_(final_path, "im3hrl run"),
      layouts_(trials) {
  h5::SilenceErrorStack();
  MoveEarlierPartAside();
  CreatePart();
  const hid_t root = file_.get();
  WriteRootAttributes(root, provenance);
  if (!trials.empty()) WriteModules(root, trials.front().modules);
  std::set<std::string> methods_written;
  for (const TrialLayout& layout : trials) {
    if (methods_written.insert(layout.method).second) CreateMethodGroup(root, layout);
    trials_.push_back(CreateTrialGroup(root, layout));
  }
  h5::Check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flush");
  h5::Check(H5Fstart_swmr_write(root), "start SWMR writing");
}

ResultWriter::~ResultWriter() {
  if (!finished_) Close();  // leaves the .part with status "running": the run did not finish
}

void ResultWriter::AppendEvaluation(int trial, const EvaluationRow& row) {
  TrialDatasets& d = trials_.at(trial);
  IM3HRL_DEMAND(static_cast<int>(row.success.size()) == d.modules &&
                    static_cast<int>(row.episodes.size()) == d.modules,
                "evaluation row size");
  const int32_t epoch = row.epoch;
  d.eval_episode.Append(&row.episode);
  d.eval_epoch.Append(&epoch);
  d.eval_env_steps.Append(&row.env_steps);
  d.eval_success.Append(row.success.data());
  d.eval_episodes.Append(row.episodes.data());
  d.eval_achievable.Append(&row.success_achievable);
}

void ResultWriter::AppendCurriculum(int trial, int64_t episode, const CurriculumState& state) {
  TrialDatasets& d = trials_.at(trial);
  IM3HRL_DEMAND(static_cast<int>(state.competence.size()) == d.modules &&
                    static_cast<int>(state.learning_progress.size()) == d.modules &&
                    static_cast<int>(state.probability.size()) == d.modules,
                "curriculum row size");
  d.curriculum_episode.Append(&episode);
  d.curriculum_c.Append(state.competence.data());
  d.curriculum_lp.Append(state.learning_progress.data());
  d.curriculum_p.Append(state.probability.data());
}

void ResultWriter::AppendTrain(int trial, int64_t episode, const std::vector<float>& metrics) {
  TrialDatasets& d = trials_.at(trial);
  IM3HRL_DEMAND(metrics.size() == d.train_metrics.size(), "train row size");
  d.train_episode.Append(&episode);
  for (size_t i = 0; i < metrics.size(); ++i) d.train_metrics[i].Append(&metrics[i]);
}

void ResultWriter::Flush() { h5::Check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush"); }

void ResultWriter::Close() {
  // Datasets and groups before the file. After a write error (a full disk) H5Fclose can fail
  // with objects still open; close whatever HDF5 still holds of this file, then the file, so
  // that nothing is left for the library to trip over later.
  trials_.clear();
  if (!file_) return;
  const unsigned kinds = H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR;
  const ssize_t open_objects = H5Fget_obj_count(file_.get(), kinds | H5F_OBJ_LOCAL);
  if (open_objects > 0) {
    std::vector<hid_t> ids(static_cast<size_t>(open_objects));
    const ssize_t n = H5Fget_obj_ids(file_.get(), kinds | H5F_OBJ_LOCAL, ids.size(), ids.data());
    for (ssize_t i = 0; i < n; ++i) {
      while (H5Iget_ref(ids[i]) > 0 && H5Idec_ref(ids[i]) >= 0) {
      }
    }
  }
  file_.Reset();
}

void ResultWriter::Finish(const std::vector<TrialOutcome>& outcomes, bool complete,
                          const std::string& run_error) {
  IM3HRL_DEMAND(outcomes.size() == layouts_.size(), "one outcome per trial");
  std::vector<std::string> paths;
  for (const TrialDatasets& d : trials_) paths.push_back(d.path);
  Close();
  // Attributes cannot be written in SWMR mode: reopen normally for the final statuses.
  h5::Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  h5::Check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "libver");
  h5::Hid file(H5Fopen(part_path_.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose);
  if (!file) {
    finished_ = true;  // nothing more can be done with it
    throw std::runtime_error("cannot reopen " + part_path_ + " to finish it" + h5::LastOsReason());
  }
  for (size_t i = 0; i < paths.size(); ++i) {
    h5::Hid group = h5::OpenGroup(file.get(), paths[i]);
    h5::WriteAttribute(group.get(), "status", std::string(StatusName(outcomes[i].status)));
    h5::WriteAttribute(group.get(), "error", outcomes[i].error);
    h5::WriteAttribute(group.get(), "wall_seconds", outcomes[i].wall_seconds);
  }
  h5::WriteAttribute(file.get(), "finished", UtcNow());
  h5::WriteAttribute(file.get(), "error", run_error);
  h5::WriteAttribute(file.get(), "status",
                     std::string(StatusName(complete ? Status::kComplete : Status::kFailed)));
  file.Reset();
  finished_ = true;
  if (complete) {
    // A compact copy replaces the .part; should copying fail (a full disk), the .part itself
    // becomes the result: complete either way, only larger.
    const std::string compact_path = final_path_ + ".compacting";
    try {
      h5::CopyFileCompacted(part_path_, compact_path);
      DurableRename(compact_path, final_path_);
      std::remove(part_path_.c_str());
      return;
    } catch (const std::runtime_error&) {
    }
    std::remove(compact_path.c_str());
    DurableRename(part_path_, final_path_);
  }
}

}  // namespace im3hrl::engine
