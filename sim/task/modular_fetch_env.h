// sim/task/modular_fetch_env.h — the Modular Goal Fetch Arm: the Simbody arm plus the task layer.
// Reset places the simulated cubes (reference distribution), resets the arm to its post-setup
// state and the distractors to their start; Step runs one 0.04 s env step and one distractor
// walk step. Everything random in an episode comes from the Rng given to Reset (the walk
// continues that episode's stream), so an episode is a function of its stream alone.
// Spec: [env] type = "modular_fetch_arm", the task's keys (ModularFetchConfig) and an optional
// [env.arm] table with the physics (FetchArmConfig; num_cubes follows the variant).
#pragma once

#include <memory>

#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "sim/arm/fetch_arm.h"
#include "sim/task/modular_fetch_task.h"

namespace im3hrl::sim::task {

struct ModularFetchEnvConfig {
  ModularFetchConfig task;
  arm::FetchArmConfig arm;

  template <typename V>
  void Visit(V& v) {
    task.Visit(v);  // the task's keys sit directly in [env]
    v("arm", arm);
  }
  void Validate() const;
  arm::FetchArmConfig ArmConfig() const;  // `arm` with the variant's number of cubes
};

class ModularFetchEnv final : public engine::ModularGoalEnv {
 public:
  explicit ModularFetchEnv(const ModularFetchEnvConfig& config);

  const engine::EnvLayout& layout() const override { return task_.layout(); }
  void Reset(engine::Rng& rng, int64_t training_episode, float* obs) override;
  void Step(const float* action, float* obs) override;
  void SampleGoal(int module, engine::Rng& rng, float* goal) override;
  void TrackGoal(int module, const float* obs, float* goal) const override;
  bool GoalMap(int module, const float* obs, float* offset, float* scale) const override;
  void AchievedGoal(const float* obs, float* ag) const override;
  float Reward(int module, const float* ag, const float* goal) const override;

  // Privileged access, for scripted experts, tools and tests.
  const arm::ArmState& state() const { return state_; }
  const ModularFetchTask& task() const { return task_; }
  arm::FetchArm& arm() { return arm_; }
  const arm::FetchArmConfig& arm_config() const { return arm_.config(); }

 private:
  arm::FetchArm arm_;  // before task_: the task needs the arm's settled g0
  ModularFetchTask task_;
  arm::ArmState state_;
  engine::Rng walk_rng_{0, "env.walk"};
  std::vector<float> obs_;  // the latest observation: SampleGoal reads the state from it
};

}  // namespace im3hrl::sim::task
