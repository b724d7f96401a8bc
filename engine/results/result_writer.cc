#include "engine/results/result_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <set>
#include <stdexcept>

#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/results/isolated.h"
#include "engine/results/result_reader.h"
#include "engine/results/series_io.h"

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
  // Every series of the schema, in its order (a group is created with its first series).
  std::map<std::string, h5::Hid> groups;
  for (const SeriesSpec& spec : kTrialSeries) {
    auto group = groups.find(spec.group);
    if (group == groups.end()) {
      group = groups.emplace(spec.group, h5::CreateGroup(g, spec.group)).first;
    }
    d.series.emplace_back(group->second.get(), spec.name, ElementTypeOf(spec.type),
                          spec.per_module ? d.modules : 0);
  }
  for (const std::string& metric : layout.train_metrics) {
    d.train_metrics.emplace_back(groups.at("train").get(), metric, h5::ElementType::kFloat32, 0);
  }
  return d;
}

ResultWriter::ResultWriter(const std::string& final_path, const Provenance& provenance,
                           const std::vector<TrialLayout>& trials, const OutputLock* held)
    : final_path_(final_path), part_path_(PartPath(final_path)), layouts_(trials) {
  if (held == nullptr) lock_.emplace(final_path, "im3hrl run");
  h5::SilenceErrorStack();
  MoveEarlierPartAside();
  try {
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
  } catch (const std::runtime_error& e) {
    // No row is in it yet: a half-made file would only be one no reader can open.
    Close();
    std::remove(part_path_.c_str());
    const std::string what = e.what();
    throw std::runtime_error(what.rfind("cannot create", 0) == 0
                                 ? what
                                 : "cannot create result file " + part_path_ + ": " + what);
  }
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
  d.series[kEvalEpisode].Append(&row.episode);
  d.series[kEvalEpoch].Append(&epoch);
  d.series[kEvalEnvSteps].Append(&row.env_steps);
  d.series[kEvalSuccess].Append(row.success.data());
  d.series[kEvalEpisodes].Append(row.episodes.data());
  d.series[kEvalSuccessAchievable].Append(&row.success_achievable);
}

void ResultWriter::AppendCurriculum(int trial, int64_t episode, const CurriculumState& state) {
  TrialDatasets& d = trials_.at(trial);
  IM3HRL_DEMAND(static_cast<int>(state.competence.size()) == d.modules &&
                    static_cast<int>(state.learning_progress.size()) == d.modules &&
                    static_cast<int>(state.probability.size()) == d.modules,
                "curriculum row size");
  d.series[kCurriculumEpisode].Append(&episode);
  d.series[kCurriculumC].Append(state.competence.data());
  d.series[kCurriculumLp].Append(state.learning_progress.data());
  d.series[kCurriculumP].Append(state.probability.data());
}

void ResultWriter::AppendTrain(int trial, int64_t episode, const std::vector<float>& metrics) {
  TrialDatasets& d = trials_.at(trial);
  IM3HRL_DEMAND(metrics.size() == d.train_metrics.size(), "train row size");
  d.series[kTrainEpisode].Append(&episode);
  for (size_t i = 0; i < metrics.size(); ++i) d.train_metrics[i].Append(&metrics[i]);
}

void ResultWriter::Flush() { h5::Check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush"); }

bool ResultWriter::Close() {
  // Datasets and groups before the file. After a write error (a full disk) H5Fclose can fail
  // with objects still open; close whatever HDF5 still holds of this file, then the file, so
  // that nothing is left for the library to trip over later.
  trials_.clear();
  if (!file_) return true;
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
  return file_.Close();
}

// The statuses are written into a fresh copy of the .part, never into the .part itself: a
// reader holding the .part (h5py following the run) cannot stand in the way, and a full disk
// cannot damage the rows already there. The copy is made, closed and read back in a forked
// child (libhdf5 1.10 can crash when the disk fills during a copy), then renamed into place.
void ResultWriter::Finish(const std::vector<TrialOutcome>& outcomes, bool complete,
                          const std::string& run_error) {
  IM3HRL_DEMAND(outcomes.size() == layouts_.size(), "one outcome per trial");
  std::vector<std::string> paths;
  for (const TrialDatasets& d : trials_) paths.push_back(d.path);
  const bool closed = Close();
  finished_ = true;
  const Status status = complete ? Status::kComplete : Status::kFailed;
  const std::string finished = UtcNow();
  const std::string copy_path = final_path_ + ".compacting";
  const auto write_finished_copy = [&] {
    h5::SilenceErrorStack();
    h5::CopyFileCompacted(part_path_, copy_path, [&](hid_t root) {
      for (size_t i = 0; i < paths.size(); ++i) {
        h5::Hid group = h5::OpenGroup(root, paths[i]);
        h5::WriteAttribute(group.get(), "status", std::string(StatusName(outcomes[i].status)));
        h5::WriteAttribute(group.get(), "error", outcomes[i].error);
        h5::WriteAttribute(group.get(), "wall_seconds", outcomes[i].wall_seconds);
      }
      h5::WriteAttribute(root, "finished", finished);
      h5::WriteAttribute(root, "error", run_error);
      h5::WriteAttribute(root, "status", std::string(StatusName(status)));
    });
    // What a reader will find: the file opens read-only and reads whole, with its status.
    const RunResults back = ReadResults(copy_path);
    if (back.status != status) {
      throw std::runtime_error(copy_path + " reads back with status " + StatusName(back.status));
    }
  };
  const IsolatedOutcome copied = RunIsolated(write_finished_copy);
  if (copied.ok) {
    // A failed run's copy replaces its .part (a reader holding the old one keeps reading it).
    DurableRename(copy_path, complete ? final_path_ : part_path_);
    if (complete) std::remove(part_path_.c_str());
    return;
  }
  std::remove(copy_path.c_str());
  // The .part is as the run left it: say whether its rows can be read.
  const IsolatedOutcome part =
      RunIsolated([&] { ReadResults(part_path_); }, std::chrono::seconds(30));
  throw std::runtime_error(
      "cannot write the finished result (" + copy_path + "): " + copied.error + "; " +
      (part.ok ? "the rows written so far are kept in " + part_path_ +
                     " (readable; its status still says \"running\")"
               : part_path_ + " cannot be read either" + (closed ? "" : " (closing it failed)") +
                     ": " + part.error));
}

}  // namespace im3hrl::engine
