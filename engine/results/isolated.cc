#include "engine/results/isolated.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <new>
#include <thread>

#include "engine/core/check.h"

namespace im3hrl::engine {
namespace {

// A file descriptor closed when it goes out of scope (or by Close()).
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { Close(); }
  void Close() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }
  int get() const { return fd_; }

 private:
  int fd_ = -1;
};

constexpr int kChildOk = 0;
constexpr int kChildInputError = 2;
constexpr int kChildError = 3;

IsolatedOutcome RunHere(const std::function<void()>& work) {
  IsolatedOutcome outcome;
  try {
    work();
    outcome.ok = true;
  } catch (const InputError& e) {
    outcome.input_error = true;
    outcome.error = e.what();
  } catch (const std::bad_alloc&) {
    outcome.error = "out of memory";
  } catch (const std::exception& e) {
    outcome.error = e.what();
  }
  return outcome;
}

}  // namespace

IsolatedOutcome RunIsolated(const std::function<void()>& work, std::chrono::seconds limit) {
  int fds[2] = {-1, -1};
  if (pipe2(fds, O_CLOEXEC) != 0) fds[0] = fds[1] = -1;  // no pipe: the message is left out
  Fd read_end(fds[0]), write_end(fds[1]);
  const pid_t pid = fork();
  if (pid < 0) return RunHere(work);
  if (pid == 0) {
    const IsolatedOutcome here = RunHere(work);
    if (!here.ok && write_end.get() >= 0) {
      // At most one pipe buffer's worth: the parent reads only after the child has exited.
      const std::string what = here.error.substr(0, 4000);
      [[maybe_unused]] const ssize_t written = write(write_end.get(), what.data(), what.size());
    }
    // No atexit handlers, no flushing of the parent's buffers, no HDF5 shutdown.
    _exit(here.ok ? kChildOk : (here.input_error ? kChildInputError : kChildError));
  }
  write_end.Close();  // so that the read below ends once the child has exited
  int status = 0;
  pid_t done = 0;
  if (limit.count() == 0) {
    while ((done = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
    }
  } else {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while ((done = waitpid(pid, &status, WNOHANG)) == 0 &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  IsolatedOutcome outcome;
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    outcome.timed_out = true;
    outcome.error = "did not finish within " + std::to_string(limit.count()) + " s";
    return outcome;
  }
  std::string message;
  char buffer[4096];
  ssize_t n;
  while (read_end.get() >= 0 && (n = read(read_end.get(), buffer, sizeof(buffer))) > 0) {
    message.append(buffer, static_cast<size_t>(n));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == kChildOk) {
    outcome.ok = true;
  } else if (WIFEXITED(status) &&
             (WEXITSTATUS(status) == kChildInputError || WEXITSTATUS(status) == kChildError)) {
    outcome.input_error = WEXITSTATUS(status) == kChildInputError;
    outcome.error = message.empty() ? "failed (no message)" : message;
  } else {
    // A signal, or a sanitizer's exit status in an instrumented build.
    outcome.crashed = true;
    outcome.error = "the HDF5 library crashed (" +
                    (WIFSIGNALED(status) ? std::string(strsignal(WTERMSIG(status)))
                                         : "exit status " + std::to_string(WEXITSTATUS(status))) +
                    ")";
  }
  return outcome;
}

}  // namespace im3hrl::engine
