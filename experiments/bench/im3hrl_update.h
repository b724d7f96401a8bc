// experiments/bench/im3hrl_update.h — the paper-size IM3HRL update, timed inside a real agent
// (bench scale, bench mpi): an Im3hrlAgent with worker_chunks = true on the 8-module Fetch env,
// 19 workers × 256 rows, its replay filled with random-policy episodes and its ensemble trained
// once, then training cycles of 4 updates with one ensemble step each (the paper's 25 per 100):
// FGRS per chunk, the ensemble's training, the proposer and DDPG, as a trial runs them.
#pragma once

#include <Eigen/Core>

#include "engine/core/team.h"

namespace im3hrl::experiments {

// Median seconds per update over `cycles` timed cycles (after one warm-up cycle), on `threads`
// threads and `team`'s ranks (null: this process alone); the low-level actor's final
// parameters in `params` (the same bits wherever it ran). False if FGRS was not active.
bool Im3hrlPaperUpdateSeconds(int threads, engine::Team* team, int cycles, double* seconds,
                              Eigen::VectorXf* params);

}  // namespace im3hrl::experiments
