#include "experiments/bench/bench_fgrs.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "algorithms/agents/fgrs.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/gemm.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/exit_codes.h"
#include "experiments/bench/im3hrl_breakdown.h"
#include "experiments/bench/median.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {

using engine::kExitBadInput;
namespace {

// Forward FLOPs of one column through layers of these widths (2 per multiply-add).
double ForwardFlops(const std::vector<int>& widths) {
  double flops = 0;
  for (size_t l = 0; l + 1 < widths.size(); ++l) flops += 2.0 * widths[l] * widths[l + 1];
  return flops;
}

// 256³ products at the networks' own backend and precision: the fraction compares FGRS with
// what its products could reach, not a bf16 rollout with an fp32 GEMM.
double GemmGflops(const algorithms::nn::NnSpec& nn, int reps) {
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(256, 256),
                        b = Eigen::MatrixXf::Random(256, 256);
  Eigen::MatrixXf c = Eigen::MatrixXf::Zero(256, 256);
  algorithms::nn::GemmWorkspace gemm(nn.Resolve());
  const double gemm_ms = MedianMillis(
      [&] {
        for (int i = 0; i < 100; ++i) {
          gemm.AddProduct(a, algorithms::nn::Op::kNone, b, algorithms::nn::Op::kNone, c);
        }
      },
      reps);
  return 100 * 2.0 * 256 * 256 * 256 / gemm_ms / 1e6;
}

// FLOPs of one imagined step: the actor's forward and one member's.
double StepFlops(const algorithms::learners::DdpgDims& dims,
                 const algorithms::models::GaussianEnsembleConfig& ensemble,
                 const engine::EnvLayout& layout) {
  std::vector<int> actor = {dims.actor_input()};
  for (int l = 0; l < algorithms::learners::DdpgConfig{}.hidden_layers; ++l) {
    actor.push_back(algorithms::learners::DdpgConfig{}.hidden_units);
  }
  actor.push_back(dims.action);
  std::vector<int> member = {layout.obs_dim + layout.action_dim};
  for (int w : ensemble.hidden_units) member.push_back(w);
  member.push_back(2 * layout.obs_dim);
  return ForwardFlops(actor) + ForwardFlops(member);
}

// --backend and --precision as a NnSpec; false (and the error printed) for a bad value.
bool ResolveNn(const BenchFgrsArgs& args, algorithms::nn::NnSpec* nn) {
  namespace alg = algorithms;
  try {
    nn->backend = engine::ResolveChoice("backend", args.backend, alg::nn::kGemmBackendNames);
    nn->precision = engine::ResolveChoice("precision", args.precision, alg::nn::kPrecisionNames);
    nn->Validate();
  } catch (const engine::ConfigError& e) {
    std::fprintf(stderr, "error: --%s %s: %s\n", e.key().c_str(), e.value().c_str(),
                 e.problem().c_str());
    return false;
  }
  return true;
}

}  // namespace

int BenchFgrsCommand(const BenchFgrsArgs& args) {
  namespace alg = algorithms;
  const int reps = std::max(1, args.repetitions);
  alg::nn::NnSpec nn;
  if (!ResolveNn(args, &nn)) return kExitBadInput;
  FgrsSetup setup(args.workers, nn, args.threads);
  const engine::EnvLayout& layout = setup.env.layout();
  const alg::learners::DdpgDims dims = setup.ddpg.dims();
  const alg::models::GaussianEnsembleConfig ensemble_config = setup.ensemble_config;
  const int n = args.workers * 256;
  alg::learners::Ddpg& ddpg = setup.ddpg;
  const alg::replay::TransitionBatch& pristine = setup.pristine;

  alg::agents::FgrsStats stats;
  const double relabel_ms = RelabelMillis(setup, reps, &stats);
  const double update_ms = MedianMillis([&] { ddpg.Update(pristine.data, args.workers); }, reps);

  const double gemm_gflops = GemmGflops(nn, reps);
  const double flops = double(stats.imagined_steps) * StepFlops(dims, ensemble_config, layout);
  const double fgrs_gflops = flops / relabel_ms / 1e6;

  std::printf("im3hrl bench fgrs — %d thread(s), networks on %s %s, median of %d repetitions\n",
              args.threads, args.backend.c_str(), args.precision.c_str(), reps);
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());
  std::printf("minibatch %d (%d workers x 256), FGRS rows %d, imagined steps %lld (mean %.1f)\n", n,
              args.workers, stats.relabeled, static_cast<long long>(stats.imagined_steps),
              stats.relabeled ? double(stats.imagined_steps) / stats.relabeled : 0.0);
  std::printf("%-52s %10.1f ms\n", "FGRS relabel (x 0.8, h_max 30, 5 x 4x200 swish)", relabel_ms);
  std::printf("%-52s %10.1f ms\n", "DDPG update of the same minibatch", update_ms);
  std::printf("GEMM 256^3 (%s %s) %.1f GFLOP/s; FGRS rollouts %.1f GFLOP/s = %.0f %% of GEMM\n",
              args.backend.c_str(), args.precision.c_str(), gemm_gflops, fgrs_gflops,
              100 * fgrs_gflops / gemm_gflops);
  BenchLine("fgrs_relabel", relabel_ms, "ms");
  BenchLine("ddpg_update_paper_batch", update_ms, "ms");
  std::printf("BENCH fgrs_vs_update ours=%.4g reference=- ratio=%.3f unit=ratio\n",
              relabel_ms / update_ms, relabel_ms / update_ms);
  BenchLine("fgrs_gemm_gflops", fgrs_gflops, "GFLOP/s");
  BenchLine("gemm_256", gemm_gflops, "GFLOP/s");
  BenchLine("fgrs_gemm_fraction", fgrs_gflops / gemm_gflops, "fraction");
  if (args.workers >= 2) {  // the split needs two minibatch sizes
    ReportIm3hrlBreakdown(setup, relabel_ms, reps);
  }
  return 0;
}

}  // namespace im3hrl::experiments
