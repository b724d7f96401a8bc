#include "experiments/bench_scale.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/module_replay.h"
#include "engine/build_info.h"
#include "engine/parallel_for.h"
#include "engine/team.h"
#include "engine/trial_runner.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {
namespace {

namespace alg = algorithms;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool SameBits(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

void SpeedupLine(const char* metric, double one, double two) {
  std::printf("BENCH %s ours=%.4g reference=%.4g ratio=%.3f unit=ratio\n", metric, two, one,
              two / one);
}

// Median seconds of `repetitions` paper-size updates on `threads` threads (and the ranks of
// `team`, if any), after one warm-up.
double UpdateSeconds(const alg::learners::Ddpg& initial, const alg::replay::TransitionBatch& batch,
                     int workers, int threads, engine::Team* team, int repetitions,
                     Eigen::VectorXf* first_params) {
  alg::learners::Ddpg ddpg = initial;
  ddpg.set_threads(threads);
  ddpg.set_team(team);
  ddpg.Update(batch.data, workers);
  *first_params = ddpg.actor().params();
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    ddpg.Update(batch.data, workers);
    times.push_back(Seconds(start));
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

class NullObserver final : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow&) override {}
  void OnCurriculum(int64_t, const engine::CurriculumState&) override {}
  void OnTrain(int64_t, const std::vector<float>&) override {}
};

// Seconds of one short CURIOUS trial on `threads` cores per trial (and the ranks of `team`, if
// any), and its final actor.
double TrialSeconds(int cycles, int threads, engine::Team* team, Eigen::VectorXf* params) {
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach", "push", "pick_place", "stack"};
  sim::task::ModularFetchEnv env(env_config);
  // One env per further thread: the episodes of a rollout call run on all of them at once.
  std::vector<std::unique_ptr<sim::task::ModularFetchEnv>> lane_envs;
  std::vector<engine::ModularGoalEnv*> more_envs;
  for (int t = 1; t < threads; ++t) {
    lane_envs.push_back(std::make_unique<sim::task::ModularFetchEnv>(env_config));
    more_envs.push_back(lane_envs.back().get());
  }
  engine::ScheduleConfig schedule;
  schedule.epochs = 1;
  schedule.cycles = cycles;
  schedule.workers = 2;
  schedule.envs_per_worker = 2;
  schedule.updates = 40;
  schedule.eval_episodes = 4;
  schedule.evaluate_before_training = false;
  const engine::AgentContext context{env, schedule, 3, threads, team};
  alg::agents::CuriousAgent agent(alg::agents::CuriousConfig{}, context);
  NullObserver observer;
  const auto start = Clock::now();
  engine::RunTrial(env, agent, schedule, 3, observer, nullptr, nullptr, {more_envs, team});
  const double seconds = Seconds(start);
  *params = agent.ddpg().actor().params();
  return seconds;
}

// A replay of random-policy episodes on the 8-module Fetch env, a paper-size minibatch
// (19 workers × 256) from it, and a DDPG learner whose normalisers have seen it.
struct UpdateSetup {
  int workers = 19;
  alg::replay::TransitionBatch batch;
  std::unique_ptr<alg::learners::Ddpg> ddpg;
};

UpdateSetup PaperSizeUpdate() {
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  const engine::EnvLayout& layout = env.layout();
  UpdateSetup setup;
  const int episodes = 64;
  alg::agents::RandomAgent random(alg::agents::RandomAgentConfig{}, layout);
  alg::replay::ModuleReplay replay(env, alg::replay::ReplayConfig{}, setup.workers, episodes);
  engine::Rng store_rng(1, "bench_scale.store");
  for (int i = 0; i < episodes; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 4, engine::ActMode::kExplore, 1, "bench", i, i, episode);
    replay.Store(episode, store_rng);
  }
  engine::Rng sample_rng(1, "bench_scale.sample");
  replay.Sample(std::vector<double>(layout.num_modules(), 1.0 / layout.num_modules()),
                setup.workers * 256, sample_rng, setup.batch);
  engine::Rng init(1, "bench_scale.init");
  setup.ddpg = std::make_unique<alg::learners::Ddpg>(
      alg::learners::DdpgConfig{},
      alg::learners::DdpgDims{layout.obs_dim, layout.num_modules(), layout.goal_dim(),
                              layout.action_dim},
      init);
  setup.ddpg->UpdateNormalizers(setup.batch.data.o, setup.batch.data.g);
  return setup;
}

void PrintBuild(const char* title) {
  std::printf("%s (OpenMP: %s, MPI: %s)\n", title,
              engine::HaveParallelThreads() ? "yes" : "no: everything runs on one thread",
              engine::HaveMpi() ? "yes" : "no");
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());
}

// Waits until every rank gets here.
void Barrier(engine::Team& team) {
  std::vector<char> all;
  std::vector<size_t> sizes;
  team.AllGather(nullptr, 0, all, sizes);
}

}  // namespace

int BenchScaleCommand(const BenchScaleArgs& args) {
  const int reps = std::max(1, args.repetitions);
  PrintBuild("im3hrl bench scale — one trial on 1 and 2 cores");

  // (1) One paper-size update.
  const UpdateSetup setup = PaperSizeUpdate();
  Eigen::VectorXf update_1, update_2;
  const double u1 =
      UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, nullptr, reps, &update_1);
  const double u2 =
      UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 2, nullptr, reps, &update_2);
  std::printf(
      "DDPG update, 19 x 256 (median of %d): 1 thread %.1f ms (%.2f updates/s), "
      "2 threads %.1f ms (%.2f updates/s); same bits: %s\n",
      reps, 1e3 * u1, 1 / u1, 1e3 * u2, 1 / u2, SameBits(update_1, update_2) ? "yes" : "NO");

  // (2) A short small-scale trial.
  Eigen::VectorXf trial_1, trial_2;
  const int trial_episodes = args.cycles * 4;
  const double t1 = TrialSeconds(args.cycles, 1, nullptr, &trial_1);
  const double t2 = TrialSeconds(args.cycles, 2, nullptr, &trial_2);
  std::printf(
      "CURIOUS trial, %d cycles x 4 episodes + 40 updates of 2 x 256: 1 thread %.1f s "
      "(%.2f episodes/s), 2 threads %.1f s (%.2f episodes/s); same bits: %s\n",
      args.cycles, t1, trial_episodes / t1, t2, trial_episodes / t2,
      SameBits(trial_1, trial_2) ? "yes" : "NO");
  SpeedupLine("update_threads2_speedup", 1 / u1, 1 / u2);
  SpeedupLine("trial_threads2_speedup", trial_episodes / t1, trial_episodes / t2);
  return SameBits(update_1, update_2) && SameBits(trial_1, trial_2) ? 0 : 1;
}

int BenchMpiCommand(const BenchScaleArgs& args) {
  std::unique_ptr<engine::Team> team;
  try {
    team = engine::StartMpiTeam(nullptr, nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const bool root = team->rank() == 0;
  const int ranks = team->size();
  const int reps = std::max(1, args.repetitions);
  if (root) PrintBuild("im3hrl bench mpi — one trial on 1 rank and on all ranks (data mode)");
  const UpdateSetup setup = PaperSizeUpdate();
  // Rank 0 alone first (the others wait, so it has the machine), then all ranks together.
  Eigen::VectorXf update_1, update_k, trial_1, trial_k;
  double u1 = 0, t1 = 0;
  const int trial_episodes = args.cycles * 4;
  if (root) {
    u1 = UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, nullptr, reps, &update_1);
    t1 = TrialSeconds(args.cycles, 1, nullptr, &trial_1);
  }
  Barrier(*team);
  const int64_t before = team->bytes_received();
  const double uk =
      UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, team.get(), reps, &update_k);
  const double update_bytes =
      static_cast<double>(team->bytes_received() - before) / (reps + 1);  // + the warm-up
  const double tk = TrialSeconds(args.cycles, 1, team.get(), &trial_k);
  // Trial-parallel mode's share-out: every rank runs a whole trial of its own at once (rank 0's
  // alone took t1 above). Throughput ratio: K trials in the slowest rank's time against one in t1.
  Barrier(*team);
  Eigen::VectorXf own_trial;
  const double own = TrialSeconds(args.cycles, 1, nullptr, &own_trial);
  std::vector<char> all;
  std::vector<size_t> sizes;
  team->AllGather(&own, sizeof(own), all, sizes);
  double slowest = 0;
  for (int r = 0; r < ranks; ++r) {
    double t = 0;
    std::memcpy(&t, all.data() + sizeof(double) * r, sizeof(t));
    slowest = std::max(slowest, t);
  }
  if (!root) return 0;
  const bool same = SameBits(update_1, update_k) && SameBits(trial_1, trial_k);
  std::printf(
      "DDPG update, 19 x 256 (median of %d): 1 rank %.1f ms, %d ranks %.1f ms; rank 0 received "
      "%.2f MB per update; same bits: %s\n",
      reps, 1e3 * u1, ranks, 1e3 * uk, update_bytes / 1e6, same ? "yes" : "NO");
  std::printf(
      "CURIOUS trial, %d cycles x 4 episodes + 40 updates of 2 x 256: 1 rank %.1f s "
      "(%.2f episodes/s), %d ranks %.1f s (%.2f episodes/s)\n",
      args.cycles, t1, trial_episodes / t1, ranks, tk, trial_episodes / tk);
  // Each rank receives every other rank's chunk gradients: (W − W/K) chunks of the actor's and
  // the critic's parameters per update, whatever the network between them.
  const double chunk_bytes =
      4.0 * (setup.ddpg->actor().num_params() + setup.ddpg->critic().num_params());
  for (const int k : {19}) {
    std::printf(
        "projection (not measured): %d ranks receive %.1f MB each per update (%d of 19 "
        "chunks of %.2f MB)\n",
        k, chunk_bytes * (19 - 19 / k) / 1e6, 19 - 19 / k, chunk_bytes / 1e6);
  }
  std::printf(
      "trials mode: %d trials at once, one per rank, in %.1f s (the slowest) against one alone "
      "in %.1f s\n",
      ranks, slowest, t1);
  SpeedupLine(("mpi_" + std::to_string(ranks) + "rank_trials_speedup").c_str(), 1 / t1,
              ranks / slowest);
  const std::string metric = "mpi_" + std::to_string(ranks) + "rank_speedup";
  SpeedupLine(metric.c_str(), trial_episodes / t1, trial_episodes / tk);
  SpeedupLine(("mpi_" + std::to_string(ranks) + "rank_update_speedup").c_str(), 1 / u1, 1 / uk);
  std::printf("BENCH mpi_update_bytes ours=%.0f unit=bytes\n", update_bytes);
  return same ? 0 : 1;
}

}  // namespace im3hrl::experiments
