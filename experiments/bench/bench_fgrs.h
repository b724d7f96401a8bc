// experiments/bench/bench_fgrs.h — `im3hrl bench fgrs`: the cost of FGRS against a DDPG update.
// On the 8-module Fetch env (obs 64), with random-policy episodes in replay, one paper-size
// minibatch (19 workers × 256 = 4 864 transitions) is relabeled by FGRS (x = 0.8, h_max = 30,
// the default 5-member 4 × 200 swish ensemble, the 3 × 256 actor) and, separately, used for one
// DDPG update; a 256³ GEMM gives this machine's rate in the same run. Prints a table and the
// BENCH lines fgrs_relabel (ms), fgrs_vs_update (ratio) and fgrs_gemm_fraction (the rollouts'
// FLOP rate over the GEMM rate; target ≥ 0.6). --backend/--precision put the actor-critic and the
// ensemble on another GEMM backend (the 256³ GEMM of the fraction stays the Eigen one).
#pragma once

#include <string>

namespace im3hrl::experiments {

struct BenchFgrsArgs {
  int repetitions = 5;
  int workers = 19;
  // The actor-critic's and the ensemble's GEMM backend and precision (docs/nn.md), e.g.
  // "onednn" and "bf16" to measure IM3HRL's relabeling on bf16 networks.
  std::string backend = "eigen";
  std::string precision = "fp32";
  // Threads for the ensemble's members and the update's chunks (--trial-threads' work split);
  // the GEMM rate of the fraction stays one core's.
  int threads = 1;
};

int BenchFgrsCommand(const BenchFgrsArgs& args);

}  // namespace im3hrl::experiments
