#include "engine/run/trial_checkpoint.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "engine/core/check.h"
#include "engine/results/content_digest.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/isolated.h"
#include "engine/results/result_writer.h"
#include "engine/results/series_io.h"
#include "engine/spec/spec_diff.h"

namespace im3hrl::engine {
namespace {

constexpr const char* kFormat = "im3hrl-trial-checkpoint";
// 2: the rows at the result schema's paths, in its types (1 held them in a layout of its own).
constexpr int64_t kVersion = 2;
constexpr const char* kDigestAttribute = "content_digest";

std::string Mismatch(hid_t root, const CheckpointIdentity& identity) {
  if (H5Aexists(root, "format") <= 0 || h5::ReadStringAttribute(root, "format") != kFormat) {
    return "not an im3hrl trial checkpoint";
  }
  const int64_t version = h5::ReadInt64Attribute(root, "version");
  if (version != kVersion) {
    return "it is a checkpoint of format version " + std::to_string(version) +
           "; this build reads version " + std::to_string(kVersion) +
           " (resume with the build that wrote it, or run again without --resume)";
  }
  if (h5::ReadStringAttribute(root, "method") != identity.method ||
      h5::ReadInt64Attribute(root, "seed") != identity.seed) {
    return "it is the checkpoint of " + h5::ReadStringAttribute(root, "method") + "/seed_" +
           std::to_string(h5::ReadInt64Attribute(root, "seed"));
  }
  const std::string spec = h5::ReadStringAttribute(root, "spec");
  if (spec != identity.spec) {
    return "it was written from another effective spec: " +
           DescribeSpecDifference(spec, identity.spec);
  }
  if (h5::ReadStringAttribute(root, "build") != identity.build) {
    return "it was written by another build (" + h5::ReadStringAttribute(root, "build") +
           "); its numbers would not continue bit-identically";
  }
  // The networks' libraries as this machine runs them (oneDNN picks its kernels by CPU): a
  // trial requeued onto another kind of node would continue on other kernels.
  const std::string backends =
      H5Aexists(root, "nn_backends") > 0 ? h5::ReadStringAttribute(root, "nn_backends") : "";
  if (backends != identity.nn_backends) {
    return "it was written where the networks ran on \"" + backends + "\", here \"" +
           identity.nn_backends +
           "\" (another CPU kind); its numbers would not continue "
           "bit-identically";
  }
  return "";
}

h5::Hid OpenCheckpoint(const std::string& path) {
  h5::SilenceErrorStack();
  h5::Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file) throw InputError(path + ": cannot open as a checkpoint" + h5::LastOsReason());
  return file;
}

void WriteHeader(hid_t root, const CheckpointIdentity& identity,
                 const TrialCheckpoint& checkpoint) {
  h5::WriteAttribute(root, "format", std::string(kFormat));
  h5::WriteAttribute(root, "version", kVersion);
  h5::WriteAttribute(root, "spec", identity.spec);
  h5::WriteAttribute(root, "build", identity.build);
  h5::WriteAttribute(root, "method", identity.method);
  h5::WriteAttribute(root, "seed", identity.seed);
  h5::WriteAttribute(root, "nn_backends", identity.nn_backends);
  h5::WriteAttribute(root, "complete", int64_t{checkpoint.complete ? 1 : 0});
  h5::WriteAttribute(root, "wall_seconds", checkpoint.wall_seconds);
  const TrialProgress& p = checkpoint.progress;
  h5::WriteAttribute(root, "next_epoch", int64_t{p.next_epoch});
  h5::WriteAttribute(root, "training_episode", p.training_episode);
  h5::WriteAttribute(root, "env_steps", p.env_steps);
  h5::WriteAttribute(root, "eval_counter", p.eval_counter);
  h5::WriteAttribute(root, "rollout_call", p.rollout_call);
}

// Appends `row` to `flat` as one row of `width` values.
template <typename T>
void AppendRow(std::vector<double>& flat, const std::vector<T>& row, size_t width,
               const char* what) {
  if (row.size() != width)
    throw std::logic_error(std::string("checkpoint rows of unequal width: ") + what);
  flat.insert(flat.end(), row.begin(), row.end());
}

// The rows as the result schema's series, at its paths and in its types and shapes
// (engine/results/series_io.h), under the root; the train metrics, which a result file keeps as
// one dataset per metric name, as one (rows × metrics) matrix train/metrics.
void WriteRows(hid_t root, const TrialRows& rows) {
  size_t modules = 0;
  if (!rows.evaluations.empty()) modules = rows.evaluations.front().success.size();
  if (!rows.curriculum.empty()) modules = rows.curriculum.front().second.competence.size();
  const size_t metrics = rows.train.empty() ? 0 : rows.train.front().second.size();
  std::vector<std::vector<double>> series(kTrialSeriesCount);
  for (const EvaluationRow& r : rows.evaluations) {
    series[kEvalEpisode].push_back(static_cast<double>(r.episode));
    series[kEvalEpoch].push_back(r.epoch);
    series[kEvalEnvSteps].push_back(static_cast<double>(r.env_steps));
    AppendRow(series[kEvalSuccess], r.success, modules, "eval/success");
    AppendRow(series[kEvalEpisodes], r.episodes, modules, "eval/episodes");
    series[kEvalSuccessAchievable].push_back(r.success_achievable);
  }
  for (const auto& [episode, state] : rows.curriculum) {
    series[kCurriculumEpisode].push_back(static_cast<double>(episode));
    AppendRow(series[kCurriculumC], state.competence, modules, "curriculum/C");
    AppendRow(series[kCurriculumLp], state.learning_progress, modules, "curriculum/LP");
    AppendRow(series[kCurriculumP], state.probability, modules, "curriculum/p");
  }
  std::vector<double> metric_rows;
  for (const auto& [episode, values] : rows.train) {
    series[kTrainEpisode].push_back(static_cast<double>(episode));
    AppendRow(metric_rows, values, metrics, "train/metrics");
  }
  h5::WriteAttribute(root, "modules", static_cast<int64_t>(modules));
  h5::WriteAttribute(root, "train_metrics", static_cast<int64_t>(metrics));
  for (int s = 0; s < kTrialSeriesCount; ++s) {
    WriteSeries(root, static_cast<TrialSeries>(s), series[s], static_cast<int>(modules));
  }
  h5::Hid train = h5::OpenGroup(root, "train");
  h5::WriteMatrix(train.get(), "metrics", h5::ElementType::kFloat32, metric_rows, 2, metrics);
}

// Row i of `flat`, `width` values a row, as T.
template <typename T>
std::vector<T> RowOf(const std::vector<double>& flat, size_t i, size_t width) {
  return std::vector<T>(flat.begin() + i * width, flat.begin() + (i + 1) * width);
}

TrialRows ReadRows(hid_t root) {
  const size_t modules = static_cast<size_t>(h5::ReadInt64Attribute(root, "modules"));
  const size_t metrics = static_cast<size_t>(h5::ReadInt64Attribute(root, "train_metrics"));
  std::vector<std::vector<double>> series(kTrialSeriesCount);
  for (int s = 0; s < kTrialSeriesCount; ++s) {
    series[s] = ReadSeries(root, "/", static_cast<TrialSeries>(s), modules);
  }
  // A series holds one value per row, or `modules` for a per-module one.
  const auto rows_of = [&](TrialSeries first, TrialSeries last, const char* group) {
    const size_t n = series[first].size();
    for (int s = first; s <= last; ++s) {
      if (series[s].size() != n * (kTrialSeries[s].per_module ? modules : 1)) {
        throw InputError(std::string("its ") + group + " rows are malformed");
      }
    }
    return n;
  };
  TrialRows rows;
  const size_t n = rows_of(kEvalEpisode, kEvalSuccessAchievable, "evaluation");
  for (size_t i = 0; i < n; ++i) {
    EvaluationRow r;
    r.episode = static_cast<int64_t>(series[kEvalEpisode][i]);
    r.epoch = static_cast<int>(series[kEvalEpoch][i]);
    r.env_steps = static_cast<int64_t>(series[kEvalEnvSteps][i]);
    r.success = RowOf<float>(series[kEvalSuccess], i, modules);
    r.episodes = RowOf<int>(series[kEvalEpisodes], i, modules);
    r.success_achievable = static_cast<float>(series[kEvalSuccessAchievable][i]);
    rows.evaluations.push_back(std::move(r));
  }
  const size_t k = rows_of(kCurriculumEpisode, kCurriculumP, "curriculum");
  for (size_t i = 0; i < k; ++i) {
    CurriculumState state;
    state.competence = RowOf<float>(series[kCurriculumC], i, modules);
    state.learning_progress = RowOf<float>(series[kCurriculumLp], i, modules);
    state.probability = RowOf<float>(series[kCurriculumP], i, modules);
    rows.curriculum.emplace_back(static_cast<int64_t>(series[kCurriculumEpisode][i]),
                                 std::move(state));
  }
  const size_t t = rows_of(kTrainEpisode, kTrainEpisode, "train");
  h5::Hid train = h5::OpenGroup(root, "train");
  const std::vector<double> metric_rows =
      ReadShaped(train.get(), "/train/", "metrics", H5T_FLOAT, 2, metrics);
  if (metric_rows.size() != t * metrics) throw InputError("its train rows are malformed");
  for (size_t i = 0; i < t; ++i) {
    rows.train.emplace_back(static_cast<int64_t>(series[kTrainEpisode][i]),
                            RowOf<float>(metric_rows, i, metrics));
  }
  return rows;
}

// The digest of the checkpoint as written, stored in it (engine/results/content_digest.h):
// computed from the file read back, so that it is what a resume will compute.
void StoreContentDigest(const std::string& tmp) {
  h5::Hid file(H5Fopen(tmp.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  h5::Check(file.get(), "reopen checkpoint " + tmp);
  const uint64_t digest = ContentDigest(file.get(), {kDigestAttribute});
  int64_t stored;
  std::memcpy(&stored, &digest, sizeof(stored));
  h5::WriteAttribute(file.get(), kDigestAttribute, stored);
  h5::Check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush " + tmp);
  if (!file.Close()) throw std::runtime_error("HDF5 error: close " + tmp + h5::LastOsReason());
}

void WriteCheckpointAndRename(const std::string& path, const CheckpointIdentity& identity,
                              const TrialCheckpoint& checkpoint, Agent* agent) {
  h5::SilenceErrorStack();
  const std::string tmp = path + ".tmp";
  const std::string stem = path.size() > 3 && path.compare(path.size() - 3, 3, ".h5") == 0
                               ? path.substr(0, path.size() - 3)
                               : path;
  // Named relative to the checkpoint's folder: a moved folder still resumes.
  const std::string store_dir = stem + ".store";
  const std::string store_name = std::filesystem::path(store_dir).filename().string();
  {
    h5::Hid file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    h5::Check(file.get(), "create checkpoint " + tmp);
    const hid_t root = file.get();
    WriteHeader(root, identity, checkpoint);
    WriteRows(root, checkpoint.rows);
    if (!checkpoint.complete) {
      IM3HRL_DEMAND(agent != nullptr, "a running trial's checkpoint needs its agent");
      std::filesystem::create_directories(store_dir);
      h5::WriteAttribute(root, kExternalBlocksDirAttribute, store_name);
      h5::Hid group = h5::CreateGroup(root, "agent");
      Hdf5Archive writer(group.get(), Hdf5Archive::Mode::kWrite);
      agent->ArchiveState(writer);
    }
    h5::Check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flush " + tmp);
    if (!file.Close()) throw std::runtime_error("HDF5 error: close " + tmp + h5::LastOsReason());
  }
  StoreContentDigest(tmp);
  DurableRename(tmp, path);  // a kill or a crash leaves the previous checkpoint whole
  if (checkpoint.complete) {
    std::error_code ignored;  // a finished trial's checkpoint links no episode blocks any more
    std::filesystem::remove_all(store_dir, ignored);
  }
}

uint64_t StoredDigest(hid_t object, const std::string& name) {
  const int64_t stored = h5::ReadInt64Attribute(object, name);
  uint64_t digest;
  std::memcpy(&digest, &stored, sizeof(digest));
  return digest;
}

// Each external episode-block file a checkpoint links is there and holds what was saved.
void VerifyBlockFile(const std::string& path, hid_t root, const ExternalLink& link) {
  const std::string file =
      link.target.front() == '/' ? link.target : DirectoryOf(path) + "/" + link.target;
  const std::string corrupt = path + ": corrupt checkpoint: its episode block file " + file;
  if (access(file.c_str(), R_OK) != 0) {
    throw InputError(corrupt + " cannot be read (" + std::strerror(errno) + ")");
  }
  std::vector<float> floats;
  try {
    h5::Hid block(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    h5::Check(block.get(), "open");
    floats = h5::ReadFloats(block.get(), "floats");
  } catch (const std::runtime_error& e) {
    throw InputError(corrupt + " is damaged or truncated (" + e.what() + ")");
  }
  h5::Hid group = h5::OpenGroup(root, link.group);
  const std::string digest = link.name + "_digest";
  if (H5Aexists(group.get(), digest.c_str()) <= 0 ||
      StoredDigest(group.get(), digest) != Digest64(floats.data(), floats.size() * sizeof(float))) {
    throw InputError(corrupt + " differs from the one that was saved (damaged or replaced)");
  }
}

// Everything a resume reads checked against what was written: the checkpoint's own contents by
// their digest, each linked block file by its own. Throws InputError naming what failed.
void VerifyCheckpoint(const std::string& path, const CheckpointIdentity& identity) {
  h5::SilenceErrorStack();
  h5::Hid file = OpenCheckpoint(path);
  const hid_t root = file.get();
  const std::string mismatch = Mismatch(root, identity);
  if (!mismatch.empty()) throw InputError(path + ": cannot resume from it: " + mismatch);
  if (H5Aexists(root, kDigestAttribute) <= 0) {
    throw InputError(path +
                     ": corrupt checkpoint: it holds no content digest (damaged, or not written "
                     "by this build)");
  }
  std::vector<ExternalLink> links;
  uint64_t digest = 0;
  try {
    digest = ContentDigest(root, {kDigestAttribute}, &links);
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": corrupt checkpoint: " + e.what());
  }
  if (digest != StoredDigest(root, kDigestAttribute)) {
    throw InputError(path +
                     ": corrupt checkpoint: its contents differ from what was written (the "
                     "content digest does not match): it was changed or damaged after it was "
                     "saved");
  }
  for (const ExternalLink& link : links) VerifyBlockFile(path, root, link);
}

// Rows a trial reports are fractions, counts and probabilities: anything else read back is
// damage that the digests did not catch (or a checkpoint of another kind).
void CheckRowRanges(const TrialRows& rows) {
  const auto fraction = [](float v) { return std::isfinite(v) && v >= 0.0f && v <= 1.0f; };
  for (size_t i = 0; i < rows.evaluations.size(); ++i) {
    const EvaluationRow& r = rows.evaluations[i];
    bool ok = fraction(r.success_achievable) && r.episode >= 0 && r.env_steps >= 0;
    for (float v : r.success) ok = ok && fraction(v);
    for (int n : r.episodes) ok = ok && n >= 0;
    if (!ok) throw InputError("evaluation row " + std::to_string(i) + " holds values out of range");
  }
  for (size_t i = 0; i < rows.curriculum.size(); ++i) {
    const CurriculumState& c = rows.curriculum[i].second;
    bool ok = rows.curriculum[i].first >= 0;
    for (float v : c.competence) ok = ok && std::isfinite(v);
    for (float v : c.learning_progress) ok = ok && std::isfinite(v);
    for (float v : c.probability) ok = ok && fraction(v);
    if (!ok) throw InputError("curriculum row " + std::to_string(i) + " holds values out of range");
  }
}

}  // namespace

std::string CheckpointRefusal(const std::string& path, const CheckpointIdentity& identity) {
  // In a forked child: libhdf5 1.10 can crash on a file whose metadata is damaged.
  const IsolatedOutcome checked = RunIsolated([&] { VerifyCheckpoint(path, identity); });
  if (checked.ok) return "";
  if (checked.input_error) return checked.error;
  return path + ": corrupt checkpoint: " + checked.error;
}

void WriteTrialCheckpoint(const std::string& path, const CheckpointIdentity& identity,
                          const TrialCheckpoint& checkpoint, Agent* agent) {
  try {
    WriteCheckpointAndRename(path, identity, checkpoint, agent);
  } catch (...) {
    // A save that failed (a full disk) leaves the previous checkpoint; its half-written
    // successor would only hold space the result file needs to be finished.
    std::remove((path + ".tmp").c_str());
    throw;
  }
}

int CheckpointNextEpoch(const std::string& path) {
  h5::Hid file = OpenCheckpoint(path);
  if (h5::ReadInt64Attribute(file.get(), "complete") != 0) return -1;
  return static_cast<int>(h5::ReadInt64Attribute(file.get(), "next_epoch"));
}

TrialCheckpoint ReadTrialCheckpoint(const std::string& path, const CheckpointIdentity& identity,
                                    Agent* agent) {
  h5::Hid file = OpenCheckpoint(path);
  const hid_t root = file.get();
  const std::string mismatch = Mismatch(root, identity);
  if (!mismatch.empty()) throw InputError(path + ": cannot resume from it: " + mismatch);
  TrialCheckpoint c;
  try {
    c.complete = h5::ReadInt64Attribute(root, "complete") != 0;
    c.wall_seconds = h5::ReadDoubleAttribute(root, "wall_seconds");
    c.progress.next_epoch = static_cast<int>(h5::ReadInt64Attribute(root, "next_epoch"));
    c.progress.training_episode = h5::ReadInt64Attribute(root, "training_episode");
    c.progress.env_steps = h5::ReadInt64Attribute(root, "env_steps");
    c.progress.eval_counter = h5::ReadInt64Attribute(root, "eval_counter");
    c.progress.rollout_call = h5::ReadInt64Attribute(root, "rollout_call");

    c.rows = ReadRows(root);
    CheckRowRanges(c.rows);
    if (!c.complete) {
      IM3HRL_DEMAND(agent != nullptr, "resuming a running trial needs its agent");
      h5::Hid group = h5::OpenGroup(root, "agent");
      Hdf5Archive reader(group.get(), Hdf5Archive::Mode::kRead);
      agent->ArchiveState(reader);
    }
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": malformed checkpoint: " + e.what());
  }
  return c;
}

}  // namespace im3hrl::engine
