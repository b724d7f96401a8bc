#include "experiments/bench/bench_fgrs.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "algorithms/agents/fgrs.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/learners/goal_proposer.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/nn/gemm.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/exit_codes.h"
#include "engine/core/schedule.h"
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

// One paper-size IM3HRL update (19 × 256) split into what worker chunks share out and what
// every rank still runs alike, each part timed here. A learner's update costs
// T(B) = serial + B·chunk (B chunks): the whole minibatch and one worker's 256 rows give both.
struct SplitCost {
  double serial_ms = 0, chunk_ms = 0;
};
template <typename F>
SplitCost Split(F&& update_with_workers, int workers, int reps) {
  const double all = MedianMillis([&] { update_with_workers(workers); }, reps);
  const double one = MedianMillis([&] { update_with_workers(1); }, reps);
  SplitCost c;
  c.chunk_ms = std::max(0.0, (all - one) / (workers - 1));
  c.serial_ms = std::max(0.0, one - c.chunk_ms);
  return c;
}

// The minibatch's first `workers` × 256 columns as a batch of their own.
algorithms::replay::TransitionColumns FirstColumns(const algorithms::replay::TransitionColumns& c,
                                                   int n) {
  algorithms::replay::TransitionColumns out = c;
  out.o = c.o.leftCols(n);
  out.o2 = c.o2.leftCols(n);
  out.g = c.g.leftCols(n);
  out.u = c.u.leftCols(n);
  out.r = c.r.leftCols(n);
  out.descriptor = c.descriptor.leftCols(n);
  return out;
}

// FGRS on one worker's chunk at a time (its columns restored before each call), ms per chunk.
std::vector<double> FgrsChunkMillis(const algorithms::replay::TransitionBatch& pristine,
                                    const algorithms::replay::ModuleReplay& replay,
                                    algorithms::learners::Ddpg& ddpg,
                                    algorithms::agents::Fgrs& fgrs, int workers, int reps) {
  const int n = 256;
  algorithms::replay::TransitionBatch batch = pristine;
  std::vector<double> chunk_ms(workers);
  for (int w = 0; w < workers; ++w) {
    chunk_ms[w] = MedianMillis(
        [&] {
          batch.data.g.middleCols(w * n, n) = pristine.data.g.middleCols(w * n, n);
          batch.data.r.middleCols(w * n, n) = pristine.data.r.middleCols(w * n, n);
          std::copy(pristine.future_step.begin() + w * n,
                    pristine.future_step.begin() + (w + 1) * n, batch.future_step.begin() + w * n);
          engine::Rng rng(1, "bench_fgrs.chunk", static_cast<uint64_t>(w));
          fgrs.Relabel(batch, w * n, n, replay.store(), ddpg, rng);
        },
        reps);
  }
  return chunk_ms;
}

// The proposer (worker chunks) on the same rows, with each column's module's goal map.
SplitCost ProposerCost(const sim::task::ModularFetchEnv& env,
                       const algorithms::replay::TransitionBatch& pristine,
                       const algorithms::replay::TransitionColumns& first, engine::Rng& init,
                       int workers, int reps) {
  namespace alg = algorithms;
  const engine::EnvLayout& layout = env.layout();
  alg::learners::GoalProposer proposer(
      alg::learners::DdpgConfig{},
      alg::learners::DdpgDims{layout.obs_dim, layout.num_modules(), layout.goal_dim(), 0}, init);
  proposer.set_worker_chunks(true);
  proposer.UpdateNormalizers(pristine.data.o, pristine.data.g);
  auto maps = [&](const alg::replay::TransitionColumns& rows) {
    alg::learners::ProposerBatch b{&rows, Eigen::MatrixXf::Zero(layout.goal_dim(), rows.size()),
                                   Eigen::MatrixXf::Zero(layout.goal_dim(), rows.size())};
    for (int j = 0; j < rows.size(); ++j) {
      const int m = pristine.module[j];
      const int offset = layout.goal_offset(m);
      env.GoalMap(m, rows.o.col(j).data(), b.offset.col(j).data() + offset,
                  b.scale.col(j).data() + offset);
    }
    return b;
  };
  const alg::learners::ProposerBatch all_rows = maps(pristine.data), first_rows = maps(first);
  return Split([&](int w) { proposer.Update(w == workers ? all_rows : first_rows, w, true); },
               workers, reps);
}

// The paper-size IM3HRL update with worker_chunks: FGRS chunk by chunk, DDPG's and the
// proposer's chunks and serial parts, the ensemble's training share (model.train_steps = 25
// steps per cycle of 100 updates); the serial fraction, and the updates' time of a paper-scale
// trial (316 × 25 × 100 updates) projected for K ranks from it (docs/scale.md).
void ReportIm3hrlUpdate(const BenchFgrsArgs& args, const sim::task::ModularFetchEnv& env,
                        const algorithms::replay::ModuleReplay& replay,
                        const algorithms::replay::TransitionBatch& pristine, double relabel_ms,
                        algorithms::learners::Ddpg& ddpg,
                        algorithms::models::GaussianEnsemble& model, algorithms::agents::Fgrs& fgrs,
                        engine::Rng& init) {
  namespace alg = algorithms;
  const int workers = args.workers, reps = std::max(1, args.repetitions), n = 256;
  const std::vector<double> chunk_ms = FgrsChunkMillis(pristine, replay, ddpg, fgrs, workers, reps);
  const alg::replay::TransitionColumns first = FirstColumns(pristine.data, n);
  const SplitCost ddpg_cost =
      Split([&](int w) { ddpg.Update(w == workers ? pristine.data : first, w); }, workers, reps);
  const SplitCost proposer_cost = ProposerCost(env, pristine, first, init, workers, reps);
  // The ensemble: 25 single-member steps of 256 real transitions per 100 updates.
  const double step_ms =
      MedianMillis([&] { model.TrainStep(0, first.o, first.u, first.o2); }, reps);
  const engine::ScheduleConfig paper;  // the paper's schedule: 316 × 25 × 100 updates
  const double model_ms = step_ms * 25.0 / paper.updates;
  const double serial = ddpg_cost.serial_ms + proposer_cost.serial_ms + model_ms;
  double chunks_total = 0;
  for (double c : chunk_ms) chunks_total += c;
  const double per_chunk = ddpg_cost.chunk_ms + proposer_cost.chunk_ms;
  // K ranks: rank r owns workers [W·r/K, W·(r+1)/K) (engine::Team::Block); the slowest decides.
  auto update_ms = [&](int ranks) {
    double slowest = 0;
    for (int r = 0; r < ranks; ++r) {
      double t = 0;
      for (int w = workers * r / ranks; w < workers * (r + 1) / ranks; ++w) {
        t += chunk_ms[w] + per_chunk;
      }
      slowest = std::max(slowest, t);
    }
    return serial + slowest;
  };
  // Without worker chunks every rank relabels all rows and runs the whole proposer.
  auto minibatch_ms = [&](int ranks) {
    const int block = (workers + ranks - 1) / ranks;
    return ddpg_cost.serial_ms + model_ms + relabel_ms + proposer_cost.serial_ms +
           workers * proposer_cost.chunk_ms + block * ddpg_cost.chunk_ms;
  };
  const double updates = double(paper.epochs) * paper.cycles * paper.updates;
  std::printf("\nIM3HRL update, %d x 256, worker_chunks = true (ms per update):\n", workers);
  std::printf("  FGRS, per worker chunk: mean %.1f (sum %.1f; the whole minibatch at once %.1f)\n",
              chunks_total / workers, chunks_total, relabel_ms);
  std::printf("  DDPG: per chunk %.2f, serial %.2f; proposer: per chunk %.2f, serial %.2f\n",
              ddpg_cost.chunk_ms, ddpg_cost.serial_ms, proposer_cost.chunk_ms,
              proposer_cost.serial_ms);
  std::printf("  ensemble training: %.2f per step of 256, %.2f per update (25 steps per 100)\n",
              step_ms, model_ms);
  const double t1 = update_ms(1);
  std::printf("  one rank %.1f, of it serial %.2f: serial fraction %.4f\n", t1, serial,
              serial / t1);
  BenchLine("im3hrl_update_serial_fraction", serial / t1, "fraction");
  std::printf(
      "projection (not measured): a paper-scale trial's %.0f updates, rollouts not included; "
      "ranks beyond %d add nothing (a chunk is one rank's):\n",
      updates, workers);
  for (int k : {1, 8, 19, 32, 64}) {
    std::printf("  K = %2d: %6.1f ms/update, %6.1f h (without worker chunks %6.1f ms, %6.1f h)\n",
                k, update_ms(k), update_ms(k) * updates / 3.6e6, minibatch_ms(k),
                minibatch_ms(k) * updates / 3.6e6);
    char name[64];
    std::snprintf(name, sizeof(name), "im3hrl_paper_updates_k%d", k);
    BenchLine(name, update_ms(k) * updates / 3.6e6, "h");
  }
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
  if (!ResolveNn(args, &nn)) return kExitBadInput;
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
  if (args.workers >= 2) {  // the split needs two minibatch sizes
    ReportIm3hrlUpdate(args, env, replay, pristine, relabel_ms, ddpg, model, fgrs, init);
  }
  return 0;
}

}  // namespace im3hrl::experiments
