#include "sim/task/modular_fetch_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/check.h"

namespace im3hrl::sim::task {

void ModularFetchEnvConfig::Validate() const {
  task.Validate();
  ArmConfig().Validate();
}

arm::FetchArmConfig ModularFetchEnvConfig::ArmConfig() const {
  arm::FetchArmConfig config = arm;
  config.num_cubes = task.num_simulated_cubes();
  return config;
}

namespace {

Eigen::Vector3d ToEigen(const arm::Vec3d& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

ModularFetchEnv::ModularFetchEnv(const ModularFetchEnvConfig& config)
    : arm_(config.ArmConfig()),
      task_(config.task, arm_.config(), ToEigen(arm_.initial_grip_position())),
      obs_(task_.layout().obs_dim) {}

void ModularFetchEnv::Reset(engine::Rng& rng, int64_t training_episode, float* obs) {
  state_ = arm_.Reset(task_.SampleCubePlacement(rng));  // identity orientation (reference)
  task_.SetEpisode(training_episode);
  task_.ResetDistractors(rng, state_.observation);
  walk_rng_ = rng;  // the walk continues this episode's stream
  task_.Observe(state_.observation, obs_.data());
  std::copy(obs_.begin(), obs_.end(), obs);
}

void ModularFetchEnv::Step(const float* action, float* obs) {
  const arm::Action a = {action[0], action[1], action[2], action[3]};
  arm_.Step(a, state_);
  task_.WalkDistractors(walk_rng_, state_.observation);
  task_.Observe(state_.observation, obs_.data());
  for (float v : obs_) {
    // The physics blew up: the trial fails with where, rather than learning from NaNs.
    if (!std::isfinite(v)) {
      throw std::runtime_error("non-finite observation after env step at t = " +
                               std::to_string(state_.time_s) + " s (physics diverged)");
    }
  }
  std::copy(obs_.begin(), obs_.end(), obs);
}

void ModularFetchEnv::SampleGoal(int module, engine::Rng& rng, float* goal) {
  task_.SampleGoal(module, rng, obs_.data(), goal);
}

void ModularFetchEnv::TrackGoal(int module, const float* obs, float* goal) const {
  task_.TrackGoal(module, obs, goal);
}

bool ModularFetchEnv::GoalMap(int module, const float* obs, float* offset, float* scale) const {
  task_.GoalMap(module, obs, offset, scale);
  return true;
}

void ModularFetchEnv::AchievedGoal(const float* obs, float* ag) const {
  task_.AchievedGoal(obs, ag);
}

float ModularFetchEnv::Reward(int module, const float* ag, const float* goal) const {
  return task_.Reward(module, ag, goal);
}

}  // namespace im3hrl::sim::task
