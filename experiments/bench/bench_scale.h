// experiments/bench/bench_scale.h — `im3hrl bench scale`: one trial on 1 and on 2 cores.
// (1) One paper-size DDPG update (19 workers × 256 transitions, 8-module Fetch dims, the 3 × 256
// actor-critic) at 1 and 2 threads: updates/s, BENCH update_threads2_speedup, and a check that
// both give the same parameter bits. (2) A short small-scale CURIOUS trial (4 modules, 2 workers
// × 2 envs, 40 updates of 2 × 256 per cycle) at --trial-threads 1 and 2: episodes/s, BENCH
// trial_threads2_speedup, and the same check on its final parameters. (3) The same for a short
// IM3HRL trial whose timed epoch runs FGRS, the ensemble's training and the proposer, with
// worker_chunks false and true: BENCH im3hrl_trial_threads2_speedup and
// im3hrl_trial_threads2_worker_chunks_speedup. Target ≥ 1.8 on a 2-core machine for each.
// `im3hrl bench mpi` (under mpirun -np K): the same update and trial on rank 0 alone, then on
// all K ranks in MPI's data-parallel mode (engine/core/team.h): BENCH mpi_<K>rank_speedup (the
// trial), mpi_<K>rank_update_speedup, the bytes rank 0 receives per update, a projection of
// that volume at 19 ranks, and the same-bits check; then the trial-parallel mode's share-out,
// a trial of its own on every rank at once: BENCH mpi_<K>rank_trials_speedup (throughput); and
// the IM3HRL trial on 1 rank and on all, both variants: BENCH mpi_<K>rank_im3hrl_speedup and
// mpi_<K>rank_im3hrl_worker_chunks_speedup. Both then time the paper-size IM3HRL update inside an
// agent on one and on all (im3hrl_update.h: BENCH im3hrl_update_threads2_speedup,
// mpi_<K>rank_im3hrl_update_speedup) and part by part, with its serial fraction and the
// projected hours of a paper-scale trial's updates (im3hrl_breakdown.h).
#pragma once

namespace im3hrl::experiments {

struct BenchScaleArgs {
  int repetitions = 5;
  int cycles = 10;        // of the small-scale trial
  int im3hrl_cycles = 5;  // of the IM3HRL trial's timed epoch (bench scale; 0: none)
  int rounds = 3;         // alternating rounds (1 and 2 threads; one rank alone and all), medians
  int ranks_per_machine = 0;  // bench mpi: consecutive ranks posing as one machine (0: MPI's)
};

int BenchScaleCommand(const BenchScaleArgs& args);
int BenchMpiCommand(const BenchScaleArgs& args);

}  // namespace im3hrl::experiments
