// sim/task/modular_fetch_task.h — the Modular Goal Fetch Arm task layer (no physics).
// Modules, goal spaces and sampling, achieved goals, sparse rewards, the observation layout, the
// distractor cubes' random walk and sensor perturbations, exactly as the public CURIOUS code
// defines them (docs/modular-fetch-arm.md).
//   variant "v5" (MultiTaskFetchArm{N}-v5): reach, push, pick_place, stack on cube 2, plus D
//     distractors (D = 0 or D >= 4); obs 55-D for D = 0, 55 + 3·(D − 1) for D >= 4 (64-D at 8).
//   variant "v3" (MultiTaskFetchArm4-v3, the perturbation study): reach, push cube 1, pick and
//     place above cube 2, push cube 3; three simulated cubes; obs 55-D.
// Cubes are named as the paper names them: cube1 = object0, cube2 = object1, cube3 = object2.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/core/visit.h"
#include "sim/arm/arm_state.h"
#include "sim/arm/fetch_arm.h"
#include "sim/arm/fetch_arm_config.h"
#include "sim/task/perturbation.h"

namespace im3hrl::sim::task {

enum class Variant { kV5, kV3 };
inline constexpr engine::Choice<Variant> kVariantNames[] = {{"v5", Variant::kV5},
                                                            {"v3", Variant::kV3}};

struct ModularFetchConfig {
  Variant variant = Variant::kV5;
  // Module names: reach, push, pick_place, stack (v5) or reach, push, pick_place_above,
  // push_cube3 (v3), in this order (a subset keeps the order), then "distractor" entries.
  std::vector<std::string> modules;
  int episode_steps = 50;
  double distance_threshold_m = 0.05;   // ε_reach
  double stack_clearance = 1.2;         // Stack also needs |grip − goal| >= 1.2 ε_reach
  double target_range_m = 0.15;         // tr: goal xy within g0 ± tr
  double object_range_m = 0.15;         // cube placement within g0 ± obj_range
  double min_separation_m = 0.1;        // cube–gripper and cube–cube at reset
  double height_offset_m = 0.42599082;  // h: the reference's hard-coded rest height of a cube
  double distractor_sigma_m = 0.005;    // random-walk step per axis per env step
  double distractor_clearance_m = 0.05;
  int distractor_reset_walk_steps = 2;  // walk steps before the first action (reference Q5)
  std::vector<PerturbationConfig> perturbation;

  template <typename V>
  void Visit(V& v) {
    v("variant", variant, kVariantNames);
    v("modules", modules, engine::kRequired);
    v("episode_steps", episode_steps);
    v("distance_threshold_m", distance_threshold_m);
    v("stack_clearance", stack_clearance);
    v("target_range_m", target_range_m);
    v("object_range_m", object_range_m);
    v("min_separation_m", min_separation_m);
    v("height_offset_m", height_offset_m);
    v("distractor_sigma_m", distractor_sigma_m);
    v("distractor_clearance_m", distractor_clearance_m);
    v("distractor_reset_walk_steps", distractor_reset_walk_steps);
    v("perturbation", perturbation);
  }
  void Validate() const;
  int num_distractors() const;
  int num_simulated_cubes() const { return variant == Variant::kV3 ? 3 : 2; }
};

class ModularFetchTask {
 public:
  // `arm`: the simulated arm (its env step and cube size); `g0`: the grip position after the
  // reference's 200-substep settle (computed by the arm).
  ModularFetchTask(const ModularFetchConfig& config, const arm::FetchArmConfig& arm,
                   const Eigen::Vector3d& g0);

  const engine::EnvLayout& layout() const { return layout_; }
  const Eigen::Vector3d& g0() const { return g0_; }

  // The simulated cubes' placements at reset (object0 first): SampleCubePlacements with this
  // config's object_range_m and min_separation_m.
  std::vector<arm::CubePlacement> SampleCubePlacement(engine::Rng& rng) const;
  // Places the distractors and walks them `distractor_reset_walk_steps` times.
  void ResetDistractors(engine::Rng& rng, const arm::ArmObservation& scene);
  void WalkDistractors(engine::Rng& rng, const arm::ArmObservation& scene);
  // Perturbations active in this episode (they key on the training-episode counter).
  void SetEpisode(int64_t training_episode);

  void Observe(const arm::ArmObservation& scene, float* obs) const;
  void AchievedGoal(const float* obs, float* ag) const;
  void SampleGoal(int module, engine::Rng& rng, const float* obs, float* goal) const;
  void TrackGoal(int module, const float* obs, float* goal) const;
  // goal = offset + scale·u for u ∈ [−1, 1]³: the map SampleGoal applies to its three draws.
  void GoalMap(int module, const float* obs, float* offset, float* scale) const;
  float Reward(int module, const float* ag, const float* goal) const;

  // The kinematic distractors' true positions (a perturbation shifts only what Observe
  // reports); index 0 = distractor1, observed as object2.
  const std::vector<Eigen::Vector3d>& distractors() const { return distractors_; }

  // The observation slots, for the experts, tools and tests.
  int obs_grip() const { return 0; }
  int obs_object(int k) const;  // position of object k (0-based: cube1, cube2, object2/cube3, ...)
  int obs_finger(int i) const { return layout_.obs_dim - 2 + i; }  // joint position, 0 = right

 private:
  enum class Kind { kReach, kPush, kPickPlace, kStack, kPickPlaceAbove, kPushCube3, kDistractor };
  struct Module {
    Kind kind;
    int object;  // the object whose position is the achieved goal (−1: the gripper)
  };
  // The observation object a perturbation's `object` names (cubeK → K − 1, distractorK → 1 + K).
  static int PerturbedObject(const std::string& name);
  Eigen::Vector3d PerceivedShift(int object) const;
  bool TooClose(const Eigen::Vector2d& candidate, int self, const arm::ArmObservation& scene) const;

  ModularFetchConfig config_;
  double env_step_s_;   // velocities are observed as displacement per env step
  double cube_size_m_;  // the Stack goal is one cube above cube 2
  Eigen::Vector3d g0_;
  engine::EnvLayout layout_;
  std::vector<Module> modules_;
  int num_distractors_ = 0;
  int num_cubes_ = 0;                   // simulated cubes (the variant's)
  std::vector<int> perturbed_objects_;  // per config_.perturbation entry
  int objects_with_features_ = 3;       // cube1, cube2, object2 get rel-pos, rotation, velocity
  std::vector<Eigen::Vector3d> distractors_;  // true positions of the kinematic distractors
  std::vector<Eigen::Vector3d> shifts_;       // perceived shift per object this episode
};

// gym's rotations.mat2euler: (x, y, z) angles of a rotation matrix, with its singular branch.
Eigen::Vector3d MatToEuler(const Eigen::Matrix3d& m);

}  // namespace im3hrl::sim::task
