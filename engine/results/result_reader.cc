#include "engine/results/result_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <limits>

#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/isolated.h"
#include "engine/results/result_schema.h"
#include "engine/results/result_writer.h"
#include "engine/results/series_io.h"

namespace im3hrl::engine {
namespace {

constexpr char kHdf5Signature[] = "\x89HDF\r\n\x1a\n";

uint64_t LittleEndian(const unsigned char* bytes, int size) {
  uint64_t value = 0;
  for (int i = size - 1; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}

// Checks, before HDF5 sees the file, what HDF5 would report badly or not at all: the OS's reason
// for not opening it, that it is an HDF5 file at all, and that it is not shorter than its
// superblock says. A truncated file matters most: HDF5's SWMR reader retries its checksummed
// metadata reads for a long time instead of failing (a copy cut short, a full disk).
void CheckFile(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": cannot open: it is a directory");
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": cannot open: not a regular file");
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  unsigned char head[64] = {};
  const ssize_t got = pread(fd, head, sizeof(head), 0);
  close(fd);
  if (got < 8 || std::memcmp(head, kHdf5Signature, 8) != 0) {
    throw InputError(path + ": not an HDF5 file (" +
                     (st.st_size == 0 ? std::string("it is empty") : "no HDF5 signature") + ")");
  }
  // The end-of-file address follows the base address (superblock versions 0-1: at byte 24 or
  // 28; versions 2-3: at byte 12, then the extension address).
  const int version = head[8];
  const int offset_size = version <= 1 ? head[13] : head[9];
  if (offset_size != 4 && offset_size != 8) {
    throw InputError(path + ": not a readable HDF5 file (superblock offset size " +
                     std::to_string(offset_size) + ")");
  }
  const int base_at = version == 0 ? 24 : (version == 1 ? 28 : 12);
  const int eof_at = base_at + 2 * offset_size;
  if (got < eof_at + offset_size) {
    throw InputError(path + ": truncated HDF5 file (" + std::to_string(st.st_size) + " bytes)");
  }
  const uint64_t base = LittleEndian(head + base_at, offset_size);
  const uint64_t eof = LittleEndian(head + eof_at, offset_size);
  if (base + eof > static_cast<uint64_t>(st.st_size)) {
    throw InputError(path + ": truncated HDF5 file (" + std::to_string(st.st_size) +
                     " bytes of the " + std::to_string(base + eof) + " its superblock records)");
  }
}

h5::Hid OpenForReading(const std::string& path, bool& swmr) {
  CheckFile(path);
  h5::SilenceErrorStack();
  h5::Hid plain(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (plain) {
    swmr = false;
    return plain;
  }
  // A file still open for writing, or left so by a killed writer, opens in SWMR read mode.
  h5::Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  // A few retries of a checksum mismatch cover a writer caught mid-flush; HDF5's default
  // (100, with growing sleeps) makes a corrupt file look like a hang.
  H5Pset_metadata_read_attempts(fapl.get(), 10);
  h5::Hid swmr_file(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get()),
                    H5Fclose);
  if (!swmr_file) {
    throw InputError(path + ": cannot open as an HDF5 file (corrupt, or not written by HDF5 " +
                     "1.10 or later)" + h5::LastOsReason());
  }
  swmr = true;
  return swmr_file;
}

// Doubles read from an integer dataset, narrowed without undefined behaviour: an int64 near
// 2^63 rounds to a double just out of range.
template <typename T>
std::vector<T> Narrow(const std::vector<double>& values) {
  std::vector<T> out;
  out.reserve(values.size());
  for (double v : values) {
    const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    if (!(v == v)) v = 0;  // NaN
    out.push_back(v <= lo ? std::numeric_limits<T>::lowest()
                          : (v >= hi ? std::numeric_limits<T>::max() : static_cast<T>(v)));
  }
  return out;
}

std::vector<float> ToFloats(const std::vector<double>& values) {
  return std::vector<float>(values.begin(), values.end());
}

// `finished`: the run says it is complete, so no row can be half written.
TrialResults ReadTrial(hid_t g, const std::string& group_path, const std::string& method,
                       const std::vector<std::string>& modules, const std::vector<int>& achievable,
                       bool finished) {
  TrialResults t;
  t.method = method;
  t.modules = modules;
  t.achievable = achievable;
  t.algorithm = h5::ReadStringAttribute(g, "algorithm");
  t.seed = h5::ReadInt64Attribute(g, "seed");
  t.status = ParseStatus(h5::ReadStringAttribute(g, "status"), group_path);
  t.error = h5::ReadStringAttribute(g, "error");
  t.wall_seconds = h5::ReadDoubleAttribute(g, "wall_seconds");
  const size_t m = modules.size();
  t.eval_episode = Narrow<int64_t>(ReadSeries(g, group_path, kEvalEpisode, m));
  t.eval_success = ToFloats(ReadSeries(g, group_path, kEvalSuccess, m));
  t.eval_episodes = Narrow<int>(ReadSeries(g, group_path, kEvalEpisodes, m));
  t.eval_success_achievable = ToFloats(ReadSeries(g, group_path, kEvalSuccessAchievable, m));
  t.curriculum_rows = static_cast<int64_t>(ReadSeries(g, group_path, kCurriculumEpisode, m).size());
  t.train_rows = static_cast<int64_t>(ReadSeries(g, group_path, kTrainEpisode, m).size());
  // The schema's other series: present, of their type class and shape.
  for (const TrialSeries other :
       {kEvalEpoch, kEvalEnvSteps, kCurriculumC, kCurriculumLp, kCurriculumP}) {
    ReadSeries(g, group_path, other, m);
  }
  // A row is appended field by field: a file read while growing, or left by a killed writer,
  // may hold one more value in some series. Keep the rows complete everywhere. A finished trial
  // has every row whole, so different lengths there mean a damaged file, not a cut.
  const size_t rows = std::min({t.eval_episode.size(), t.eval_success.size() / m,
                                t.eval_episodes.size() / m, t.eval_success_achievable.size()});
  if (finished &&
      (t.eval_episode.size() != rows || t.eval_success.size() != rows * m ||
       t.eval_episodes.size() != rows * m || t.eval_success_achievable.size() != rows)) {
    throw InputError(group_path + ": the evaluation series of a finished trial differ in length (" +
                     std::to_string(t.eval_episode.size()) + " episodes, " +
                     std::to_string(t.eval_success.size() / m) + " success rows, " +
                     std::to_string(t.eval_episodes.size() / m) + " episode-count rows, " +
                     std::to_string(t.eval_success_achievable.size()) + " achievable-mean values)");
  }
  t.eval_episode.resize(rows);
  t.eval_success.resize(rows * m);
  t.eval_episodes.resize(rows * m);
  t.eval_success_achievable.resize(rows);
  return t;
}

}  // namespace

RunResults ReadResults(const std::string& path) {
  RunResults run;
  run.path = path;
  h5::Hid file = OpenForReading(path, run.opened_while_incomplete);
  const hid_t root = file.get();
  try {
    if (H5Aexists(root, "format") <= 0 ||
        h5::ReadStringAttribute(root, "format") != kResultFormat) {
      throw InputError(path + ": not an im3hrl result file (no format=\"im3hrl-results\")");
    }
    run.format = h5::ReadStringAttribute(root, "format");
    run.format_version = h5::ReadInt64Attribute(root, "format_version");
    if (run.format_version != kResultFormatVersion) {
      throw InputError(path + ": result format_version " + std::to_string(run.format_version) +
                       " is not supported (this build reads version " +
                       std::to_string(kResultFormatVersion) + ")");
    }
    run.status = ParseStatus(h5::ReadStringAttribute(root, "status"), path);
    run.error = h5::ReadStringAttribute(root, "error");
    run.started = h5::ReadStringAttribute(root, "started");
    run.finished = h5::ReadStringAttribute(root, "finished");
    run.git_commit = h5::ReadStringAttribute(root, "git_commit");
    run.git_state = h5::ReadStringAttribute(root, "git_state");
    run.build = h5::ReadStringAttribute(root, "build");
    run.spec = h5::ReadStringAttribute(root, "spec");
    run.spec_path = h5::ReadStringAttribute(root, "spec_path");
    if (H5Aexists(root, "shard") > 0) run.shard = h5::ReadStringAttribute(root, "shard");
    if (H5Aexists(root, "merged_from") > 0) {
      run.merged_from = h5::ReadStringAttribute(root, "merged_from");
    }
    RequireHardLinks(root, "trials", "group trials");
    RequireHardLinks(root, "modules/name", "dataset modules/name");
    if (!h5::Exists(root, "trials")) return run;
    h5::Hid trials = h5::OpenGroup(root, "trials");
    for (const std::string& method : h5::ChildNames(trials.get())) {
      const std::string method_path = "trials/" + method + "/";
      RequireHardLinks(trials.get(), method + "/modules/name",
                       "dataset " + method_path + "modules/name");
      h5::Hid method_group = h5::OpenGroup(trials.get(), method);
      const std::vector<std::string> modules = h5::ReadStrings(method_group.get(), "modules/name");
      if (modules.empty()) throw InputError("dataset " + method_path + "modules/name is empty");
      const std::vector<int> achievable = Narrow<int>(
          ReadShaped(method_group.get(), method_path, "modules/achievable", H5T_INTEGER, 1, 0));
      if (achievable.size() != modules.size()) {
        throw InputError("dataset " + method_path + "modules/achievable has " +
                         std::to_string(achievable.size()) + " values for " +
                         std::to_string(modules.size()) + " modules");
      }
      for (const std::string& child : h5::ChildNames(method_group.get())) {
        if (child.rfind("seed_", 0) != 0) continue;
        try {
          RequireHardLinks(method_group.get(), child, "group " + method_path + child);
          h5::Hid g = h5::OpenGroup(method_group.get(), child);
          run.trials.push_back(ReadTrial(g.get(), method_path + child + "/", method, modules,
                                         achievable, run.status == Status::kComplete));
        } catch (const InputError&) {
          throw;
        } catch (const std::runtime_error& e) {
          throw InputError("group " + method_path + child + ": " + e.what());
        }
      }
    }
  } catch (const InputError& e) {
    const std::string what = e.what();
    throw InputError(what.rfind(path + ":", 0) == 0 ? what
                                                    : path + ": malformed result file: " + what);
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": malformed result file: " + e.what());
  } catch (const std::bad_alloc&) {
    throw InputError(path + ": malformed result file: a dataset does not fit in memory");
  }
  return run;
}

constexpr std::chrono::seconds kIsolatedReadLimit{30};

RunResults ReadResultsIsolated(const std::string& path) {
  // The child passes a refusal's message back, so a bad file is read once, within the time
  // limit, and never again unbounded by the parent. Bounded: some corrupt files (found by
  // fuzzing) keep HDF5 busy for minutes; a real result file reads in well under a second.
  const IsolatedOutcome outcome = RunIsolated([&] { ReadResults(path); }, kIsolatedReadLimit);
  if (!outcome.ok) {
    if (outcome.input_error) throw InputError(outcome.error);
    // "the HDF5 library crashed (Segmentation fault)" → "... crashed reading it (...)".
    std::string how = outcome.error;
    if (outcome.crashed) how.insert(how.find(" ("), " reading it");
    throw InputError(path +
                     ": malformed result file: " + (outcome.timed_out ? "reading it " + how : how));
  }
  return ReadResults(path);
}

}  // namespace im3hrl::engine
