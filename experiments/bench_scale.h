// experiments/bench_scale.h — `im3hrl bench scale`: one trial on 1 and on 2 cores.
// (1) One paper-size DDPG update (19 workers × 256 transitions, 8-module Fetch dims, the 3 × 256
// actor-critic) at 1 and 2 threads: updates/s, BENCH update_threads2_speedup, and a check that
// both give the same parameter bits. (2) A short small-scale CURIOUS trial (4 modules, 2 workers
// × 2 envs, 40 updates of 2 × 256 per cycle) at --trial-threads 1 and 2: episodes/s, BENCH
// trial_threads2_speedup, and the same check on its final parameters. Target ≥ 1.8 on a 2-core
// machine for each; only the updates' worker chunks run in parallel today (rollouts and FGRS do
// not), so the trial's speedup is bounded by the updates' share of its time.
#pragma once

namespace im3hrl::experiments {

struct BenchScaleArgs {
  int repetitions = 5;
  int cycles = 10;  // of the small-scale trial
};

int BenchScaleCommand(const BenchScaleArgs& args);

}  // namespace im3hrl::experiments
