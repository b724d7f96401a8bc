#include "engine/result_reader.h"

#include <algorithm>

#include "engine/check.h"
#include "engine/hdf5_util.h"
#include "engine/result_writer.h"

namespace im3hrl::engine {
namespace {

h5::Hid OpenForReading(const std::string& path, bool& swmr) {
  h5::SilenceErrorStack();
  h5::Hid plain(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (plain) {
    swmr = false;
    return plain;
  }
  // A file still open for writing, or left so by a killed writer, opens in SWMR read mode.
  h5::Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  h5::Hid swmr_file(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get()),
                    H5Fclose);
  if (!swmr_file) throw InputError(path + ": cannot open as an HDF5 file");
  swmr = true;
  return swmr_file;
}

std::vector<int64_t> ReadInt64s(hid_t parent, const std::string& name) {
  std::vector<int64_t> out;
  for (double v : h5::ReadAsDouble(parent, name)) out.push_back(static_cast<int64_t>(v));
  return out;
}

std::vector<float> ReadFloats(hid_t parent, const std::string& name) {
  std::vector<float> out;
  for (double v : h5::ReadAsDouble(parent, name)) out.push_back(static_cast<float>(v));
  return out;
}

}  // namespace

RunResults ReadResults(const std::string& path) {
  RunResults run;
  run.path = path;
  h5::Hid file = OpenForReading(path, run.opened_while_incomplete);
  const hid_t root = file.get();
  if (H5Aexists(root, "format") <= 0 || h5::ReadStringAttribute(root, "format") != kResultFormat) {
    throw InputError(path + ": not an im3hrl result file (no format=\"im3hrl-results\")");
  }
  try {
    run.format = h5::ReadStringAttribute(root, "format");
    run.format_version = h5::ReadInt64Attribute(root, "format_version");
    run.status = h5::ReadStringAttribute(root, "status");
    run.error = h5::ReadStringAttribute(root, "error");
    run.started = h5::ReadStringAttribute(root, "started");
    run.finished = h5::ReadStringAttribute(root, "finished");
    run.git_commit = h5::ReadStringAttribute(root, "git_commit");
    run.git_state = h5::ReadStringAttribute(root, "git_state");
    run.build = h5::ReadStringAttribute(root, "build");
    run.spec = h5::ReadStringAttribute(root, "spec");
    run.spec_path = h5::ReadStringAttribute(root, "spec_path");
    if (!h5::Exists(root, "trials")) return run;
    h5::Hid trials = h5::OpenGroup(root, "trials");
    for (const std::string& method : h5::ChildNames(trials.get())) {
      h5::Hid method_group = h5::OpenGroup(trials.get(), method);
      const std::vector<std::string> modules = h5::ReadStrings(method_group.get(), "modules/name");
      std::vector<int> achievable;
      for (double a : h5::ReadAsDouble(method_group.get(), "modules/achievable")) {
        achievable.push_back(static_cast<int>(a));
      }
      for (const std::string& child : h5::ChildNames(method_group.get())) {
        if (child.rfind("seed_", 0) != 0) continue;
        h5::Hid g = h5::OpenGroup(method_group.get(), child);
        TrialResults t;
        t.method = method;
        t.modules = modules;
        t.achievable = achievable;
        t.algorithm = h5::ReadStringAttribute(g.get(), "algorithm");
        t.seed = h5::ReadInt64Attribute(g.get(), "seed");
        t.status = h5::ReadStringAttribute(g.get(), "status");
        t.error = h5::ReadStringAttribute(g.get(), "error");
        t.wall_seconds = h5::ReadDoubleAttribute(g.get(), "wall_seconds");
        t.eval_episode = ReadInt64s(g.get(), "eval/episode");
        t.eval_success = ReadFloats(g.get(), "eval/success");
        for (double v : h5::ReadAsDouble(g.get(), "eval/episodes")) {
          t.eval_episodes.push_back(static_cast<int>(v));
        }
        t.eval_success_achievable = ReadFloats(g.get(), "eval/success_achievable");
        t.curriculum_rows = static_cast<int64_t>(ReadInt64s(g.get(), "curriculum/episode").size());
        t.train_rows = static_cast<int64_t>(ReadInt64s(g.get(), "train/episode").size());
        // A row is appended field by field: a file read while growing, or left by a killed
        // writer, may hold one more value in some series. Keep the rows complete everywhere.
        const size_t modules_count = std::max<size_t>(1, t.modules.size());
        const size_t rows =
            std::min({t.eval_episode.size(), t.eval_success.size() / modules_count,
                      t.eval_episodes.size() / modules_count, t.eval_success_achievable.size()});
        t.eval_episode.resize(rows);
        t.eval_success.resize(rows * t.modules.size());
        t.eval_episodes.resize(rows * t.modules.size());
        t.eval_success_achievable.resize(rows);
        run.trials.push_back(std::move(t));
      }
    }
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": malformed result file: " + e.what());
  }
  return run;
}

}  // namespace im3hrl::engine
