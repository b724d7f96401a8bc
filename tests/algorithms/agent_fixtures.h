// tests/algorithms/agent_fixtures.h — the small point-mass tasks and schedules the agent tests
// share: 20-step episodes with a 0.1 m threshold and a few thousand updates, which DDPG+HER
// learns in seconds, so learning assertions stay cheap in CI.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/schedule.h"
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

}  // namespace im3hrl::algorithms
