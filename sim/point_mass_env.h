// sim/point_mass_env.h — PLACEHOLDER environment: a point mass on a plane reaching 2-D goals.
// Deterministic and cheap (no physics engine), with the same modular structure as the Fetch
// arm: "reach" modules (move the point to a goal) and "distractor" modules (a point that
// random-walks out of reach; its goals can never be achieved). Used as a fast fixture for
// engine tests and to run the pipeline end to end.
//   obs = [point x, y, distractor_1 x, y, ...]; action = 2-D velocity command in [-1, 1].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/modular_goal_env.h"
#include "engine/rng.h"
#include "sim/perturbation.h"

namespace im3hrl::sim {

struct PointMassConfig {
  std::vector<std::string> modules = {"reach", "distractor"};
  int episode_steps = 50;
  double step_m = 0.1;                           // displacement per step at |a| = 1
  double threshold_m = 0.05;                     // success distance
  double goal_range_m = 0.8;                     // goals uniform in [-range, range]^2
  double distractor_walk_m = 0.02;               // std of the distractors' random walk per step
  std::vector<PerturbationConfig> perturbation;  // object "point" or "distractorK"

  template <typename V>
  void Visit(V& v) {
    v("modules", modules);
    v("episode_steps", episode_steps);
    v("step_m", step_m);
    v("threshold_m", threshold_m);
    v("goal_range_m", goal_range_m);
    v("distractor_walk_m", distractor_walk_m);
    v("perturbation", perturbation);
  }
  void Validate() const;
};

class PointMassEnv final : public engine::ModularGoalEnv {
 public:
  explicit PointMassEnv(const PointMassConfig& config);

  const engine::EnvLayout& layout() const override { return layout_; }
  void Reset(engine::Rng& rng, int64_t training_episode, float* obs) override;
  void Step(const float* action, float* obs) override;
  void SampleGoal(int module, engine::Rng& rng, float* goal) override;
  void AchievedGoal(const float* obs, float* ag) const override;
  float Reward(int module, const float* ag, const float* goal) const override;

 private:
  void Observe(float* obs) const;

  PointMassConfig config_;
  engine::EnvLayout layout_;
  int num_distractors_ = 0;
  std::vector<int> module_object_;  // 0 = the point, k = distractor k
  double x_ = 0, y_ = 0;
  std::vector<double> distractors_;      // x, y per distractor
  std::vector<double> perceived_shift_;  // 2 per object, active this episode
  engine::Rng walk_rng_{0, "env.walk"};
};

}  // namespace im3hrl::sim
