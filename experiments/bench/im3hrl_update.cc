#include "experiments/bench/im3hrl_update.h"

#include <chrono>
#include <vector>

#include "algorithms/agents/im3hrl_agent.h"
#include "algorithms/agents/random_agent.h"
#include "engine/core/agent.h"
#include "engine/run/trial_runner.h"
#include "experiments/bench/median.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {

bool Im3hrlPaperUpdateSeconds(int threads, engine::Team* team, int cycles, double* seconds,
                              Eigen::VectorXf* params) {
  namespace alg = algorithms;
  using Clock = std::chrono::steady_clock;
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  engine::ScheduleConfig schedule;  // the paper's 19 workers × 256
  schedule.updates = 4;
  alg::agents::Im3hrlConfig config;
  config.worker_chunks = true;
  config.model.warmup_episodes = 64;
  config.model.train_steps = 1;  // 25 per 100 updates, as the paper-scale specs
  const engine::AgentContext context{env, schedule, 3, threads, team};
  alg::agents::Im3hrlAgent agent(config, context);
  // Every rank stores the same episodes: the replay is the same on all, as in a trial.
  alg::agents::RandomAgent random(alg::agents::RandomAgentConfig{}, env.layout());
  for (int i = 0; i < 64; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 4, engine::ActMode::kExplore, 1, "bench", i, i, episode);
    agent.Store(episode);
  }
  agent.EndRolloutCall();
  std::vector<float> metrics;
  agent.TrainCycle(metrics);  // warm-up: the ensemble's first training, the workspaces
  std::vector<double> times;
  for (int c = 0; c < cycles; ++c) {
    if (team != nullptr) team->Barrier();
    const auto start = Clock::now();
    agent.TrainCycle(metrics);
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count() / schedule.updates);
  }
  *seconds = Median(times);
  *params = agent.ddpg().actor().params();
  return agent.fgrs_active();
}

}  // namespace im3hrl::experiments
