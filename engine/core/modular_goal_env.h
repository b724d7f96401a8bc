// engine/core/modular_goal_env.h — the environment interface every agent sees.
// A modular goal environment has N modules, each a family of goals with its own sparse reward.
// Agents see only this interface (never sim/), so the same agents run on any such environment.
// Observations, goals and actions are float32 arrays whose sizes come from EnvLayout.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace im3hrl::engine {

class Rng;

struct ModuleInfo {
  std::string name;   // "reach", "push", "pick_place", "stack", "distractor1", ...
  int goal_dim = 0;   // size of this module's goal slot
  int ag_offset = 0;  // start of this module's slot in the achieved-goal vector
  int ag_dim = 0;     // >= goal_dim; the first goal_dim values are what a goal is compared with
  bool achievable = true;
};

struct EnvLayout {
  int obs_dim = 0;
  int action_dim = 0;
  int ag_dim = 0;  // achieved-goal vector: the module slots concatenated
  int episode_steps = 0;
  std::vector<ModuleInfo> modules;

  int num_modules() const { return static_cast<int>(modules.size()); }
  // The modular goal vector concatenates every module's goal slot; only the active one is non-zero.
  int goal_dim() const;
  int goal_offset(int module) const;
};

class ModularGoalEnv {
 public:
  virtual ~ModularGoalEnv() = default;
  virtual const EnvLayout& layout() const = 0;

  // Starts an episode. `training_episode` counts training episodes so far (perturbations key on
  // it).
  virtual void Reset(Rng& rng, int64_t training_episode, float* obs) = 0;
  virtual void Step(const float* action, float* obs) = 0;

  // Samples a goal for `module` given the episode's current state: goal_dim values (the slot only).
  virtual void SampleGoal(int module, Rng& rng, float* goal) = 0;
  // The goal of `module` that a unit action u ∈ [−1, 1]^goal_dim stands for, per dimension
  // goal = offset + scale·u (offset may depend on `obs`: the Stack goal sits on cube 2; scale 0
  // marks a dimension the action does not set). Pure, so a high-level policy can propose goals
  // without drawing random numbers; SampleGoal draws u uniformly and maps it this way (up to
  // float rounding). Returns false if this env has no such map (agents that need it refuse it).
  virtual bool GoalMap(int /*module*/, const float* /*obs*/, float* /*offset*/,
                       float* /*scale*/) const {
    return false;
  }
  // Refreshes a state-dependent goal after a step (the Stack goal follows cube 2). Default: fixed.
  virtual void TrackGoal(int module, const float* obs, float* goal) const;

  // The achieved-goal vector (ag_dim values) of an observation: a pure function of `obs`, so that
  // relabeling and model rollouts can evaluate imagined observations.
  virtual void AchievedGoal(const float* obs, float* ag) const = 0;
  // Sparse reward in {-1, 0} (0 = success) of `module`'s goal slot against an achieved-goal vector.
  // Pure and thread-safe: replay recomputes rewards with it.
  virtual float Reward(int module, const float* ag, const float* goal) const = 0;
};

}  // namespace im3hrl::engine
