// engine/results/output_lock.h — the exclusive lock every writer of a result file (a run, a merge)
// holds on `<path>.lock` for as long as it writes `<path>`, so two processes never write one file
// at once. The lock file is removed when the lock is released; a process that locked a lock file
// another process had just removed notices (the path no longer names the inode it locked) and
// tries again, so two writers can never both believe they hold the lock.
#pragma once

#include <string>

namespace im3hrl::engine {

class OutputLock {
 public:
  // Throws InputError if the lock file cannot be created (the OS reason given) or another
  // process holds the lock (`holder` names what the message says the other process is).
  explicit OutputLock(const std::string& path, const std::string& holder = "im3hrl process");
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string lock_path_;
  int fd_ = -1;
};

}  // namespace im3hrl::engine
