#include "engine/run/checkpoint_dir.h"

#include <filesystem>
#include <fstream>
#include <regex>

#include "engine/core/check.h"

namespace im3hrl::engine {
namespace fs = std::filesystem;
namespace {

bool IsTrialCheckpoint(const std::string& name) {
  static const std::regex pattern(R"(trial_[0-9]+\.h5(\.tmp)?)");
  return std::regex_match(name, pattern);
}

bool IsTrialStore(const std::string& name) {
  static const std::regex pattern(R"(trial_[0-9]+\.store)");
  return std::regex_match(name, pattern);
}

// A block file of the archive (engine/results/hdf5_archive.cc names them "<group path>.<block>
// .g<generation>.h5") and nothing else.
bool IsBlockFile(const std::string& name) {
  static const std::regex pattern(R"([A-Za-z0-9_.]+\.g[0-9]+\.h5)");
  return std::regex_match(name, pattern);
}

}  // namespace

std::string CheckpointDir(const std::string& out_path) { return out_path + ".ckpt"; }

std::string CheckpointPath(const std::string& out_path, int trial) {
  return CheckpointDir(out_path) + "/trial_" + std::to_string(trial) + ".h5";
}

std::string CheckpointDirRefusal(const std::string& out_path) {
  const std::string dir = CheckpointDir(out_path);
  std::error_code error;
  const fs::file_status status = fs::symlink_status(dir, error);
  if (status.type() == fs::file_type::not_found) return "";
  if (error) return dir + ": cannot look at it (" + error.message() + ")";
  if (status.type() != fs::file_type::directory) {
    return dir +
           " exists and is not a folder (the run keeps its checkpoints there): move it away "
           "or choose another --out";
  }
  if (fs::exists(dir + "/" + kCheckpointMarker, error)) return "";
  fs::directory_iterator entries(dir, error);
  if (error) return dir + ": cannot list it (" + error.message() + ")";
  if (entries == fs::directory_iterator()) return "";  // empty: nothing of anyone's to lose
  return dir + " exists and was not made by im3hrl (no " + kCheckpointMarker + " in it; it holds " +
         entries->path().filename().string() +
         "): the run would keep its checkpoints there and delete them: move it away or choose "
         "another --out";
}

void PrepareCheckpointDir(const std::string& out_path) {
  const std::string dir = CheckpointDir(out_path);
  const std::string refusal = CheckpointDirRefusal(out_path);
  if (!refusal.empty()) throw InputError(refusal);
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw InputError("cannot create " + dir + ": " + error.message());
  const std::string marker = dir + "/" + kCheckpointMarker;
  if (!fs::exists(marker, error)) {
    std::ofstream out(marker);
    out << "Made by im3hrl for the checkpoints of " << out_path
        << "; removed with them when the run completes.\n";
    if (!out.flush()) throw InputError("cannot write " + marker);
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (IsTrialCheckpoint(name) && entry.path().extension() == ".tmp") fs::remove(entry, error);
  }
}

std::string RemoveCheckpointDir(const std::string& out_path) {
  const std::string dir = CheckpointDir(out_path);
  std::error_code error;
  // Without the marker the engine wrote nothing there: nothing to remove, nothing to report.
  if (!fs::exists(dir + "/" + kCheckpointMarker, error)) return "";
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (IsTrialCheckpoint(name)) {
      fs::remove(entry.path(), error);
    } else if (IsTrialStore(name) && entry.is_directory(error)) {
      for (const fs::directory_entry& block : fs::directory_iterator(entry.path(), error)) {
        if (IsBlockFile(block.path().filename().string())) fs::remove(block.path(), error);
      }
      fs::remove(entry.path(), error);  // only if empty
    }
  }
  fs::remove(dir + "/" + kCheckpointMarker, error);
  if (fs::remove(dir, error)) return "";
  return dir;
}

}  // namespace im3hrl::engine
