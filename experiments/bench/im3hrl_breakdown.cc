#include "experiments/bench/im3hrl_breakdown.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/goal_proposer.h"
#include "engine/core/schedule.h"
#include "engine/run/trial_runner.h"
#include "experiments/bench/median.h"

namespace im3hrl::experiments {

void BenchLine(const char* metric, double ours, const char* unit) {
  std::printf("BENCH %s ours=%.4g reference=- ratio=- unit=%s\n", metric, ours, unit);
}

namespace {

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
}  // namespace

void ReportIm3hrlBreakdown(FgrsSetup& setup, double relabel_ms, int reps) {
  namespace alg = algorithms;
  const int workers = setup.workers, n = 256;
  const sim::task::ModularFetchEnv& env = setup.env;
  const alg::replay::ModuleReplay& replay = setup.replay;
  const alg::replay::TransitionBatch& pristine = setup.pristine;
  alg::learners::Ddpg& ddpg = setup.ddpg;
  alg::models::GaussianEnsemble& model = setup.model;
  alg::agents::Fgrs& fgrs = setup.fgrs;
  engine::Rng& init = setup.init;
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

FgrsSetup::FgrsSetup(int workers_in, const algorithms::nn::NnSpec& nn, int threads)
    : workers(workers_in),
      env(EnvConfig()),
      replay(env, algorithms::replay::ReplayConfig{}, workers, 64),
      pristine(FillAndSample(env, replay, workers * 256)),
      init(1, "bench_fgrs.init"),
      ddpg(DdpgConfigOn(nn),
           algorithms::learners::DdpgDims{env.layout().obs_dim, env.layout().num_modules(),
                                          env.layout().goal_dim(), env.layout().action_dim},
           init),
      ensemble_config(EnsembleConfigOn(nn)),
      model(ensemble_config, env.layout().obs_dim, env.layout().action_dim, init),
      fgrs(algorithms::agents::FgrsConfig{}, env, model) {
  ddpg.set_threads(threads);
  ddpg.UpdateNormalizers(pristine.data.o, pristine.data.g);
  model.set_threads(threads);
  model.FitInputScaler(pristine.data.o, pristine.data.u);
  fgrs.Observe(pristine.data.o);
}

sim::task::ModularFetchEnvConfig FgrsSetup::EnvConfig() {
  sim::task::ModularFetchEnvConfig config;
  config.task.modules = {"reach",      "push",       "pick_place", "stack",
                         "distractor", "distractor", "distractor", "distractor"};
  return config;
}

algorithms::learners::DdpgConfig FgrsSetup::DdpgConfigOn(const algorithms::nn::NnSpec& nn) {
  algorithms::learners::DdpgConfig config;
  config.nn = nn;
  return config;
}

algorithms::models::GaussianEnsembleConfig FgrsSetup::EnsembleConfigOn(
    const algorithms::nn::NnSpec& nn) {
  algorithms::models::GaussianEnsembleConfig config;
  config.nn = nn;
  return config;
}

double RelabelMillis(FgrsSetup& setup, int reps, algorithms::agents::FgrsStats* stats) {
  algorithms::replay::TransitionBatch batch = setup.pristine;
  return MedianMillis(
      [&] {
        batch = setup.pristine;
        engine::Rng rng(1, "bench_fgrs.relabel");
        *stats = setup.fgrs.Relabel(batch, setup.replay.store(), setup.ddpg, rng);
      },
      reps);
}

}  // namespace im3hrl::experiments
