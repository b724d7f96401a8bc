#include "engine/results/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "engine/core/check.h"

namespace im3hrl::engine {

OutputLock::OutputLock(const std::string& path, const std::string& holder)
    : lock_path_(path + ".lock") {
  // A releasing holder unlinks the file before it closes it, so a lock won on a file opened just
  // before that unlink is a lock on a name nobody else will find. Bounded: each retry means
  // another process released a lock in the meantime.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    // The user's path is at fault (a missing folder, no permission, a directory in the way).
    if (fd < 0) throw InputError("cannot create " + lock_path_ + ": " + std::strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      close(fd);
      throw InputError(path + ": another " + holder + " is writing this file (" + lock_path_ +
                       " is locked); choose another --out");
    }
    struct stat held, named;
    if (fstat(fd, &held) == 0 && stat(lock_path_.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
      fd_ = fd;
      return;
    }
    close(fd);
  }
  throw InputError("cannot lock " + lock_path_ + ": it keeps being replaced by other processes");
}

OutputLock::~OutputLock() {
  // Unlink while still holding the lock: whoever opens the name afterwards creates a new file.
  unlink(lock_path_.c_str());
  close(fd_);
}

}  // namespace im3hrl::engine
