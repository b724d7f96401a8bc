// experiments/bench/bench_nn.h — `im3hrl bench nn`: network speed, ours vs libtorch, on one core.
// Measures in one run (median over repetitions of the mean over many iterations, after warm-up):
// a 256³ float GEMM on the kernel the networks use, forward+backward of a 96→256→256→256→4 ReLU
// MLP at batch 256, a full DDPG update at the 8-module sizes (actor 96 → 4, critic 100 → 1,
// batch 256: targets, critic and actor gradients, two Adam steps) and single-sample acting; then
// runs the libtorch program tests/bench/torch_nn_bench (if built) for the same workloads, and
// prints a table plus BENCH lines. Every network figure is measured per GEMM backend
// and precision this build has (eigen fp32; onednn fp32 and bf16), plus the paper-size update
// (19 × 256) and the update hours of a paper-scale trial projected from it.
#pragma once

#include <cstdint>
#include <string>

namespace im3hrl::experiments {

struct BenchNnArgs {
  int repetitions = 7;
  std::string torch_bench;  // path of torch_nn_bench; empty: the build's default location
  // The paper-scale schedule the projection uses (the CLI reads it from --paper-spec): training
  // cycles of one trial (epochs × cycles) and network updates per cycle.
  std::string paper_spec;
  int64_t paper_cycles = 316 * 25;
  int paper_updates = 100;
};

int BenchNnCommand(const BenchNnArgs& args);

}  // namespace im3hrl::experiments
