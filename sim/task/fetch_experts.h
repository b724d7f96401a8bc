// sim/task/fetch_experts.h — scripted experts for the Modular Goal Fetch Arm, one skill per module.
// FetchExpert is an engine::Agent (spec algorithm "expert") that reads only the observation (in
// the task's layout) and the goal: Reach moves the grip to the goal; Push, Pick & Place (and the
// v3 variants) grasp the cube and carry it to the goal, holding it there; Stack carries cube 1
// onto cube 2, releases it and backs away; distractor modules hold still. A phase machine per
// episode, reset in BeginEpisode; deterministic (the Rng is never used to act). It learns
// nothing: Store and TrainCycle only count, and modules are selected uniformly.
#pragma once

#include <string>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/modular_goal_env.h"
#include "sim/arm/arm_state.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::sim::task {

struct FetchExpertConfig {
  double gain = 1.5;                // action = clip(gain · (target − grip) / action_scale_m)
  double hover_m = 0.05;            // grip above the cube centre before descending onto it
  double transit_height_m = 0.065;  // carried cube's centre above its rest height when crossing
  int close_steps = 3;              // env steps with the fingers closing before lifting
  double retreat_m = 0.09;          // Stack: grip this far above the released cube's centre

  template <typename V>
  void Visit(V& v) {
    v("gain", gain);
    v("hover_m", hover_m);
    v("transit_height_m", transit_height_m);
    v("close_steps", close_steps);
    v("retreat_m", retreat_m);
  }
  void Validate() const;  // throws engine::ConfigError
};

class FetchExpert final : public engine::Agent {
 public:
  enum class Skill { kIdle, kReach, kCarry, kStack };
  enum class Phase { kApproach, kDescend, kGrasp, kCarry, kRelease, kRetreat };

  // Reads `env`'s layout (module names decide the skills; throws engine::InputError for a
  // module it has no skill for), observation slots and arm constants; keeps no reference to it.
  FetchExpert(const FetchExpertConfig& config, const ModularFetchEnv& env);

  int SelectModule(engine::Rng& rng) override;
  // One lane (the default PrepareLanes): the controller's phase carries over between steps.
  void BeginEpisode(int lane, int module, engine::ActMode mode) override;
  void Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
           engine::Rng& rng, float* action) override;
  void RecordSelfEvaluation(int module, bool success) override;
  void Store(const engine::Episode& episode) override;
  void EndRolloutCall() override {}
  void TrainCycle(std::vector<float>& metrics) override;
  engine::CurriculumState Curriculum() const override;
  std::vector<std::string> TrainMetricNames() const override { return MetricNames(); }
  static std::vector<std::string> MetricNames() { return {"stored_episodes"}; }

  Skill skill(int module) const { return plans_[module].skill; }
  Phase phase() const { return phase_; }

 private:
  struct Plan {
    Skill skill = Skill::kIdle;
    int object = 0;  // the cube carried (observation object index)
  };
  struct View;    // the observation entries the skills read
  struct Slots {  // where the task's observation holds them
    int grip;
    int object[3];
    int finger[2];
  };

  arm::Action Reach(const View& v, const arm::Vec3d& goal);
  arm::Action Carry(const View& v, const Plan& plan, const arm::Vec3d& goal);
  // Carry's steps: where the cube is to end, the phase's transition, the phase's action.
  arm::Vec3d CarryPlace(const View& v, const Plan& plan, const arm::Vec3d& goal) const;
  void AdvanceCarryPhase(const View& v, const Plan& plan, const arm::Vec3d& place);
  arm::Action CarryAction(const View& v, const Plan& plan, const arm::Vec3d& place) const;
  arm::Action Toward(const arm::Vec3d& grip, const arm::Vec3d& target, double fingers) const;
  // Whether the cube `object`, moved one env step toward `target`, would be near another cube.
  static bool NearOther(const View& v, int object, const arm::Vec3d& target);
  // `place` for the cube `object`, moved out of any other cube's footprint.
  arm::Vec3d BesideOthers(const View& v, int object, arm::Vec3d place) const;
  void Next(Phase phase);

  FetchExpertConfig config_;
  engine::EnvLayout layout_;
  Slots slots_;
  double action_scale_m_;
  double cube_size_m_;
  std::vector<Plan> plans_;
  Phase phase_ = Phase::kApproach;
  int steps_in_phase_ = 0;
  int episode_step_ = 0;
  int regrasps_ = 0;
  double rest_z_m_ = 0;  // the carried cube's centre height at the episode's first step
  arm::Vec3d hold_m_{};  // Stack: where the grip waits after backing away
  arm::Vec3d
      last_cube_m_{};  // the carried cube at the previous step (its speed decides the release)
  std::vector<int> attempts_, successes_;
  int64_t stored_episodes_ = 0;
};

}  // namespace im3hrl::sim::task
