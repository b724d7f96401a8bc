// experiments/bench_memory.h — `im3hrl bench memory`: peak resident memory of one CURIOUS trial
// at the paper's buffer sizes (1e6 transitions per module buffer, the 8-module env).
// Fills every module buffer to capacity with distinct episodes (the worst case: no episode shared
// between buffers), runs a few paper-scale updates (19 workers × 256), and reports the process's
// peak RSS (VmHWM) and the replay's own allocation.
#pragma once

namespace im3hrl::experiments {

struct BenchMemoryArgs {
  int buffer_transitions = 1000000;
  int updates = 5;
};

int BenchMemoryCommand(const BenchMemoryArgs& args);

}  // namespace im3hrl::experiments
