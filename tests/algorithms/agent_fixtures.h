// tests/algorithms/agent_fixtures.h — the small point-mass tasks and schedules the agent tests
// share: 20-step episodes with a 0.1 m threshold and a few thousand updates, which DDPG+HER
// learns in seconds, so learning assertions stay cheap in CI; RunCall, one rollout call of the
// trial loop by hand (the checkpoint tests continue saved and loaded agents side by side).
#pragma once

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/schedule.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"

namespace im3hrl::algorithms {

inline sim::fixtures::PointMassConfig PointMassTask(std::vector<std::string> modules) {
  sim::fixtures::PointMassConfig config;
  config.modules = std::move(modules);
  config.episode_steps = 20;
  config.threshold_m = 0.1;
  return config;
}

// 2 workers × 2 envs, 20 updates of 128 per cycle.
inline engine::ScheduleConfig SmallSchedule(int epochs, int cycles, int eval_episodes) {
  engine::ScheduleConfig s;
  s.epochs = epochs;
  s.cycles = cycles;
  s.workers = 2;
  s.envs_per_worker = 2;
  s.updates = 20;
  s.batch_size = 128;
  s.eval_episodes = eval_episodes;
  return s;
}

// One rollout call of the trial loop by hand (a self-evaluation first, then stored training
// episodes, the curriculum update and a training cycle); returns the cycle's metrics.
inline std::vector<float> RunCall(engine::ModularGoalEnv& env, engine::Agent& agent,
                                  const engine::ScheduleConfig& schedule, int64_t call) {
  engine::Episode episode;
  for (int e = 0; e < schedule.episodes_per_cycle(); ++e) {
    const int64_t index = call * schedule.episodes_per_cycle() + e;
    engine::Rng module_rng(1, "test.module", static_cast<uint64_t>(index));
    const int module = agent.SelectModule(module_rng);
    const bool self_evaluation = e == 0;
    engine::RunEpisode(
        env, agent, module, self_evaluation ? engine::ActMode::kExploit : engine::ActMode::kExplore,
        1, "train", index, index, episode,
        self_evaluation ? engine::EpisodeKind::kSelfEvaluation : engine::EpisodeKind::kTraining);
    if (self_evaluation) {
      agent.RecordSelfEvaluation(module, episode.success);
    } else {
      agent.Store(episode);
    }
  }
  agent.EndRolloutCall();
  std::vector<float> metrics;
  agent.TrainCycle(metrics);
  return metrics;
}

inline bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

}  // namespace im3hrl::algorithms
