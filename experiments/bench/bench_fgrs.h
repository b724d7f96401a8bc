// experiments/bench/bench_fgrs.h — `im3hrl bench fgrs`: the cost of FGRS against a DDPG update.
// On the 8-module Fetch env (obs 64), with random-policy episodes in replay, one paper-size
// minibatch (19 workers × 256 = 4 864 transitions) is relabeled by FGRS (x = 0.8, h_max = 30,
// the default 5-member 4 × 200 swish ensemble, the 3 × 256 actor) and, separately, used for one
// DDPG update; a 256³ GEMM gives this machine's rate in the same run. Prints a table and the
// BENCH lines fgrs_relabel (ms), fgrs_vs_update (ratio) and fgrs_gemm_fraction (the rollouts'
// FLOP rate over the GEMM rate; target ≥ 0.6). --backend/--precision put the actor-critic and the
// ensemble on another GEMM backend (the 256³ GEMM of the fraction stays the Eigen one).
// Then the paper-size IM3HRL update with worker_chunks: FGRS per worker chunk, DDPG's and the
// proposer's per-chunk and serial times (from the whole minibatch and one chunk), the ensemble's
// training per update; BENCH im3hrl_update_serial_fraction and im3hrl_paper_updates_k{1,8,19,
// 32,64} (hours of a paper-scale trial's updates on K ranks: a projection, docs/scale.md).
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
