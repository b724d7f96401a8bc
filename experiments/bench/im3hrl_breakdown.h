// experiments/bench/im3hrl_breakdown.h — FGRS and the paper-size IM3HRL update, part by part
// (bench fgrs, bench scale, bench mpi). FgrsSetup: the 8-module Fetch env, a replay of 64
// random-policy episodes, one W × 256 minibatch from it, the default DDPG learner and 5-member
// ensemble (scaler and normalisers fitted on the minibatch) and FGRS. ReportIm3hrlBreakdown times
// FGRS on each worker's chunk, DDPG's and the proposer's per-chunk and serial costs (from the
// whole minibatch and one chunk: T(B) = serial + B·chunk) and the ensemble's training per update
// (25 steps per 100 updates), then prints the serial fraction and the projected hours of a
// paper-scale trial's updates on K = 1, 8, 19, 32, 64 ranks with worker chunks and without
// (docs/scale.md): BENCH im3hrl_update_serial_fraction, im3hrl_paper_updates_k<K>.
#pragma once

#include "algorithms/agents/fgrs.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/rng.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {

struct FgrsSetup {
  FgrsSetup(int workers, const algorithms::nn::NnSpec& nn, int threads);
  int workers;
  sim::task::ModularFetchEnv env;
  algorithms::replay::ModuleReplay replay;
  algorithms::replay::TransitionBatch pristine;  // the minibatch, never relabeled
  engine::Rng init;
  algorithms::learners::Ddpg ddpg;
  algorithms::models::GaussianEnsembleConfig ensemble_config;
  algorithms::models::GaussianEnsemble model;
  algorithms::agents::Fgrs fgrs;

 private:
  static sim::task::ModularFetchEnvConfig EnvConfig();
  static algorithms::learners::DdpgConfig DdpgConfigOn(const algorithms::nn::NnSpec& nn);
  static algorithms::models::GaussianEnsembleConfig EnsembleConfigOn(
      const algorithms::nn::NnSpec& nn);
};

// One relabel of the whole minibatch, ms (median of `reps` after a warm-up); its statistics.
double RelabelMillis(FgrsSetup& setup, int reps, algorithms::agents::FgrsStats* stats);
// Needs setup.workers >= 2.
void ReportIm3hrlBreakdown(FgrsSetup& setup, double relabel_ms, int reps);
// "BENCH metric ours=... reference=- ratio=- unit=..."
void BenchLine(const char* metric, double ours, const char* unit);

}  // namespace im3hrl::experiments
