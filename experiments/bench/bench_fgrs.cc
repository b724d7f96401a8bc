#include "experiments/bench/bench_fgrs.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "algorithms/agents/fgrs.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/gemm.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/exit_codes.h"
#include "engine/run/trial_runner.h"
#include "experiments/bench/median.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {

using engine::kExitBadInput;
namespace {

using Clock = std::chrono::steady_clock;

// Median over `repetitions` of one call's time in ms, after one warm-up call.
template <typename F>
double MedianMillis(F&& f, int repetitions) {
  f();
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    f();
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return Median(times);
}

// Forward FLOPs of one column through layers of these widths (2 per multiply-add).
double ForwardFlops(const std::vector<int>& widths) {
  double flops = 0;
  for (size_t l = 0; l + 1 < widths.size(); ++l) flops += 2.0 * widths[l] * widths[l + 1];
  return flops;
}

void BenchLine(const char* metric, double ours, const char* unit) {
  std::printf("BENCH %s ours=%.4g reference=- ratio=- unit=%s\n", metric, ours, unit);
}

// Random-policy episodes into `replay`, then a minibatch of `n` from it.
algorithms::replay::TransitionBatch FillAndSample(sim::task::ModularFetchEnv& env,
                                                  algorithms::replay::ModuleReplay& replay, int n) {
  const engine::EnvLayout& layout = env.layout();
  algorithms::agents::RandomAgent random(algorithms::agents::RandomAgentConfig{}, layout);
  engine::Rng store_rng(1, "bench_fgrs.store");
  for (int i = 0; i < 64; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 4, engine::ActMode::kExplore, 1, "bench", i, i, episode);
    replay.Store(episode, store_rng);
  }
  algorithms::replay::TransitionBatch batch;
  engine::Rng sample_rng(1, "bench_fgrs.sample");
  replay.Sample(std::vector<double>(layout.num_modules(), 1.0 / layout.num_modules()), n,
                sample_rng, batch);
  return batch;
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

}  // namespace

int BenchFgrsCommand(const BenchFgrsArgs& args) {
  namespace alg = algorithms;
  const int reps = std::max(1, args.repetitions);
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  const engine::EnvLayout& layout = env.layout();

  // Replay with random-policy episodes, and one paper-size minibatch from it.
  alg::replay::ModuleReplay replay(env, alg::replay::ReplayConfig{}, args.workers, 64);
  const int n = args.workers * 256;
  const alg::replay::TransitionBatch pristine = FillAndSample(env, replay, n);

  engine::Rng init(1, "bench_fgrs.init");
  const alg::learners::DdpgDims dims{layout.obs_dim, layout.num_modules(), layout.goal_dim(),
                                     layout.action_dim};
  alg::nn::NnSpec nn;
  try {
    nn.backend = engine::ResolveChoice("backend", args.backend, alg::nn::kGemmBackendNames);
    nn.precision = engine::ResolveChoice("precision", args.precision, alg::nn::kPrecisionNames);
    nn.Validate();
  } catch (const engine::ConfigError& e) {
    std::fprintf(stderr, "error: --%s %s: %s\n", e.key().c_str(), e.value().c_str(),
                 e.problem().c_str());
    return kExitBadInput;
  }
  alg::learners::DdpgConfig ddpg_config;
  ddpg_config.nn = nn;
  alg::learners::Ddpg ddpg(ddpg_config, dims, init);
  ddpg.set_threads(args.threads);
  ddpg.UpdateNormalizers(pristine.data.o, pristine.data.g);
  alg::models::GaussianEnsembleConfig ensemble_config;
  ensemble_config.nn = nn;
  alg::models::GaussianEnsemble model(ensemble_config, layout.obs_dim, layout.action_dim, init);
  model.set_threads(args.threads);
  alg::models::TransitionSet fit;
  fit.state = pristine.data.o;
  fit.action = pristine.data.u;
  fit.next_state = pristine.data.o2;
  model.FitInputScaler(fit.state, fit.action);
  alg::agents::Fgrs fgrs(alg::agents::FgrsConfig{}, env, model);
  fgrs.Observe(pristine.data.o);

  alg::replay::TransitionBatch batch = pristine;
  alg::agents::FgrsStats stats;
  const double relabel_ms = MedianMillis(
      [&] {
        batch = pristine;
        engine::Rng rng(1, "bench_fgrs.relabel");
        stats = fgrs.Relabel(batch, replay.store(), ddpg, rng);
      },
      reps);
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
  return 0;
}

}  // namespace im3hrl::experiments
