// engine/results/isolated.h — runs a piece of HDF5 work in a forked child, so that a crash inside
// libhdf5 1.10 (it can crash on a corrupt file and in its error path when the disk fills during
// an object copy) ends in a message instead of taking the process down with none. The child
// passes an exception's message back through a pipe. For the steps that read or copy whole files
// once (checking a result or a checkpoint, compacting, finishing): the parent must not be in the
// middle of other HDF5 work on another thread.
#pragma once

#include <chrono>
#include <functional>
#include <string>

namespace im3hrl::engine {

struct IsolatedOutcome {
  bool ok = false;
  bool input_error = false;  // the work threw InputError (a bad file rather than a failure)
  bool crashed = false;      // the child died of a signal (or a sanitizer's exit status)
  bool timed_out = false;    // the child was killed at the time limit
  std::string error;         // the exception's message, or how the child ended
};

// `limit` 0: no time limit. If fork() fails the work runs in this process (unprotected).
IsolatedOutcome RunIsolated(const std::function<void()>& work,
                            std::chrono::seconds limit = std::chrono::seconds(0));

}  // namespace im3hrl::engine
