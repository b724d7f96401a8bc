// experiments/bench/bench_memory.h — `im3hrl bench memory`: peak resident memory of one CURIOUS
// trial at the paper's buffer sizes (1e6 transitions per module buffer, the 8-module env). Fills
// every module buffer to capacity with distinct episodes (the worst case: no episode shared between
// buffers), runs a few paper-scale updates (19 workers × 256), and reports the process's peak RSS
// (VmHWM) and the replay's own allocation. With --checkpoint DIR it then writes the trial's
// checkpoint there (engine/run/trial_checkpoint.h, as a run does), reads it back into a fresh agent
// and reports its size and times (BENCH checkpoint_write, checkpoint_size).
#pragma once

#include <string>

namespace im3hrl::experiments {

struct BenchMemoryArgs {
  int buffer_transitions = 1000000;
  int updates = 5;
  std::string checkpoint_dir;  // "": no checkpoint
};

int BenchMemoryCommand(const BenchMemoryArgs& args);

}  // namespace im3hrl::experiments
