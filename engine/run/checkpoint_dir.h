// engine/run/checkpoint_dir.h — the folder OUT.ckpt/ where a run's trials keep their checkpoints,
// and what the engine may delete in it. The engine marks a folder it made (kCheckpointMarker)
// and deletes only what it can prove it wrote: the marker, trial_<i>.h5 (and its .tmp) and the
// block files under trial_<i>.store/. A folder of that name that it did not make, or a file of
// that name, is refused before the run writes anything.
#pragma once

#include <iosfwd>
#include <string>

namespace im3hrl::engine {

inline constexpr const char* kCheckpointMarker = "IM3HRL_CHECKPOINTS";

// Where a run writing `out_path` keeps its trials' checkpoints; removed once the run completes.
std::string CheckpointDir(const std::string& out_path);
std::string CheckpointPath(const std::string& out_path, int trial);

// "" if the run may use CheckpointDir(out_path) (absent, empty, or marked as made by im3hrl),
// else why not (a file of that name, a folder of someone else's, an unreadable one).
std::string CheckpointDirRefusal(const std::string& out_path);

// Creates the folder (if absent) and its marker; leftover trial_<i>.h5.tmp files of a killed
// save are removed. Throws InputError naming the folder and the OS reason on failure.
void PrepareCheckpointDir(const std::string& out_path);

// Removes what the engine wrote in the folder, then the folder if nothing else is left in it;
// returns the folder if it had to keep it ("" if it is gone, or was never the engine's).
std::string RemoveCheckpointDir(const std::string& out_path);

}  // namespace im3hrl::engine
