#include "experiments/bench_scale.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/module_replay.h"
#include "engine/build_info.h"
#include "engine/parallel_for.h"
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

// Median seconds of `repetitions` paper-size updates on `threads` threads, after one warm-up.
double UpdateSeconds(const alg::learners::Ddpg& initial, const alg::replay::TransitionBatch& batch,
                     int workers, int threads, int repetitions, Eigen::VectorXf* first_params) {
  alg::learners::Ddpg ddpg = initial;
  ddpg.set_threads(threads);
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

// Seconds of one short CURIOUS trial on `threads` cores per trial, and its final actor.
double TrialSeconds(int cycles, int threads, Eigen::VectorXf* params) {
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
  const engine::AgentContext context{env, schedule, 3, threads};
  alg::agents::CuriousAgent agent(alg::agents::CuriousConfig{}, context);
  NullObserver observer;
  const auto start = Clock::now();
  engine::RunTrial(env, agent, schedule, 3, observer, nullptr, nullptr, {more_envs});
  const double seconds = Seconds(start);
  *params = agent.ddpg().actor().params();
  return seconds;
}

}  // namespace

int BenchScaleCommand(const BenchScaleArgs& args) {
  const int reps = std::max(1, args.repetitions);
  std::printf("im3hrl bench scale — one trial on 1 and 2 cores (OpenMP: %s)\n",
              engine::HaveParallelThreads() ? "yes" : "no: everything runs on one thread");
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());

  // (1) One paper-size update, from a replay of random-policy episodes.
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  const engine::EnvLayout& layout = env.layout();
  const int workers = 19, episodes = 64;
  alg::agents::RandomAgent random(alg::agents::RandomAgentConfig{}, layout);
  alg::replay::ModuleReplay replay(env, alg::replay::ReplayConfig{}, workers, episodes);
  engine::Rng store_rng(1, "bench_scale.store");
  for (int i = 0; i < episodes; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 4, engine::ActMode::kExplore, 1, "bench", i, i, episode);
    replay.Store(episode, store_rng);
  }
  alg::replay::TransitionBatch batch;
  engine::Rng sample_rng(1, "bench_scale.sample");
  replay.Sample(std::vector<double>(layout.num_modules(), 1.0 / layout.num_modules()),
                workers * 256, sample_rng, batch);
  engine::Rng init(1, "bench_scale.init");
  alg::learners::Ddpg ddpg(
      alg::learners::DdpgConfig{},
      {layout.obs_dim, layout.num_modules(), layout.goal_dim(), layout.action_dim}, init);
  ddpg.UpdateNormalizers(batch.data.o, batch.data.g);
  Eigen::VectorXf update_1, update_2;
  const double u1 = UpdateSeconds(ddpg, batch, workers, 1, reps, &update_1);
  const double u2 = UpdateSeconds(ddpg, batch, workers, 2, reps, &update_2);
  std::printf(
      "DDPG update, 19 x 256 (median of %d): 1 thread %.1f ms (%.2f updates/s), "
      "2 threads %.1f ms (%.2f updates/s); same bits: %s\n",
      reps, 1e3 * u1, 1 / u1, 1e3 * u2, 1 / u2, SameBits(update_1, update_2) ? "yes" : "NO");

  // (2) A short small-scale trial.
  Eigen::VectorXf trial_1, trial_2;
  const int trial_episodes = args.cycles * 4;
  const double t1 = TrialSeconds(args.cycles, 1, &trial_1);
  const double t2 = TrialSeconds(args.cycles, 2, &trial_2);
  std::printf(
      "CURIOUS trial, %d cycles x 4 episodes + 40 updates of 2 x 256: 1 thread %.1f s "
      "(%.2f episodes/s), 2 threads %.1f s (%.2f episodes/s); same bits: %s\n",
      args.cycles, t1, trial_episodes / t1, t2, trial_episodes / t2,
      SameBits(trial_1, trial_2) ? "yes" : "NO");
  SpeedupLine("update_threads2_speedup", 1 / u1, 1 / u2);
  SpeedupLine("trial_threads2_speedup", trial_episodes / t1, trial_episodes / t2);
  return SameBits(update_1, update_2) && SameBits(trial_1, trial_2) ? 0 : 1;
}

}  // namespace im3hrl::experiments
