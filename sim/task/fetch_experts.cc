#include "sim/task/fetch_experts.h"

#include <algorithm>
#include <cmath>

#include "engine/core/check.h"
#include "engine/core/rng.h"
#include "sim/tools/scripted.h"

namespace im3hrl::sim::task {
namespace {

using engine::Require;
using tools::Distance;
using tools::DistanceXY;
using tools::kClose;
using tools::kOpen;

// An opening below this after closing means the fingers met each other, not the cube.
constexpr double kMissedOpening_m = 0.03;
// Farther than this from the grip, a carried cube has been dropped.
constexpr double kDroppedDistance_m = 0.03;
// Two cubes closer than this (centres, in xy) can touch: 5 cm faces plus room for a turn.
constexpr double kCubeClearance_m = 0.075;
// The farthest the grip moves in one env step (60 % of 0.05 m, with margin).
constexpr double kMaxStep_m = 0.035;

arm::Vec3d Read3(const float* p) { return {p[0], p[1], p[2]}; }

}  // namespace

// Positions as the observation gives them (docs/modular-fetch-arm.md): the grip, the three
// physical objects and the pads' opening from the finger joint positions.
struct FetchExpert::View {
  arm::Vec3d grip;
  arm::Vec3d object[3];
  double opening_m;

  View(const float* obs, const Slots& at)
      : grip(Read3(obs + at.grip)),
        opening_m(arm::FetchArmConfig::FingerOpening(obs[at.finger[0]], obs[at.finger[1]])) {
    for (int k = 0; k < 3; ++k) object[k] = Read3(obs + at.object[k]);
  }
};

void FetchExpertConfig::Validate() const {
  Require(gain > 0 && gain <= 5, "gain", gain, "must be in (0, 5]");
  Require(hover_m >= 0.045 && hover_m <= 0.3, "hover_m", hover_m,
          "must be in [0.045, 0.3]: the open pads reach 2 cm below the grip");
  Require(transit_height_m >= 0 && transit_height_m <= 0.3, "transit_height_m", transit_height_m,
          "must be in [0, 0.3]");
  Require(close_steps >= 1 && close_steps <= 20, "close_steps", close_steps, "must be in [1, 20]");
  Require(retreat_m >= 0.07 && retreat_m <= 0.3, "retreat_m", retreat_m,
          "must be in [0.07, 0.3]: Stack needs the grip 6 cm from the goal");
}

FetchExpert::FetchExpert(const FetchExpertConfig& config, const ModularFetchEnv& env)
    : config_(config),
      layout_(env.layout()),
      action_scale_m_(env.arm_config().action_scale_m),
      cube_size_m_(env.arm_config().cube_size_m()) {
  config_.Validate();
  const ModularFetchTask& task = env.task();
  slots_.grip = task.obs_grip();
  for (int k = 0; k < 3; ++k) slots_.object[k] = task.obs_object(k);
  for (int i = 0; i < 2; ++i) slots_.finger[i] = task.obs_finger(i);
  for (const engine::ModuleInfo& m : layout_.modules) {
    Plan plan;
    if (m.name == "reach") {
      plan = {Skill::kReach, 0};
    } else if (m.name == "push" || m.name == "pick_place" || m.name == "pick_place_above") {
      plan = {Skill::kCarry, 0};  // Push only asks for the cube at the goal on the table
    } else if (m.name == "push_cube3") {
      plan = {Skill::kCarry, 2};
    } else if (m.name == "stack") {
      plan = {Skill::kStack, 0};
    } else if (m.name.rfind("distractor", 0) == 0) {
      plan = {Skill::kIdle, 0};
    } else {
      throw engine::InputError("the expert has no skill for module \"" + m.name +
                               "\" (it knows the modular_fetch_arm modules)");
    }
    plans_.push_back(plan);
  }
  attempts_.assign(plans_.size(), 0);
  successes_.assign(plans_.size(), 0);
}

int FetchExpert::SelectModule(engine::Rng& rng) {
  return static_cast<int>(rng.UniformInt(plans_.size()));
}

void FetchExpert::BeginEpisode(int /*lane*/, int /*module*/, engine::ActMode /*mode*/) {
  phase_ = Phase::kApproach;
  steps_in_phase_ = 0;
  episode_step_ = 0;
  regrasps_ = 0;
}

void FetchExpert::Next(Phase phase) {
  phase_ = phase;
  steps_in_phase_ = 0;
}

bool FetchExpert::NearOther(const View& v, int object, const arm::Vec3d& target) {
  const arm::Vec3d& cube = v.object[object];
  const double dx = target[0] - cube[0], dy = target[1] - cube[1];
  const double d = std::hypot(dx, dy);
  const double s = d > kMaxStep_m ? kMaxStep_m / d : 1.0;
  const arm::Vec3d next = {cube[0] + s * dx, cube[1] + s * dy, cube[2]};
  for (int k = 0; k < 3; ++k) {
    if (k != object && DistanceXY(next, v.object[k]) < kCubeClearance_m) return true;
  }
  return false;
}

// A goal on (or just above) the table may overlap another cube: the cube then goes beside it,
// at the nearest spot where neither it nor the pads (1.6 cm outside its faces along y, the
// fingers' axis) touch the other cube.
arm::Vec3d FetchExpert::BesideOthers(const View& v, int object, arm::Vec3d place) const {
  const double apart_x_m = cube_size_m_ + 0.006;
  const double apart_y_m = cube_size_m_ + 0.022;
  for (int k = 0; k < 3; ++k) {
    const arm::Vec3d& other = v.object[k];
    const double dx = place[0] - other[0], dy = place[1] - other[1];
    if (k == object || place[2] - other[2] > cube_size_m_ + 0.005 || std::abs(dx) >= apart_x_m ||
        std::abs(dy) >= apart_y_m) {
      continue;
    }
    if (apart_x_m - std::abs(dx) < apart_y_m - std::abs(dy)) {
      place[0] = other[0] + (dx >= 0 ? apart_x_m : -apart_x_m);
    } else {
      place[1] = other[1] + (dy >= 0 ? apart_y_m : -apart_y_m);
    }
  }
  return place;
}

arm::Action FetchExpert::Toward(const arm::Vec3d& grip, const arm::Vec3d& target,
                                double fingers) const {
  return tools::Toward(grip, target, fingers, action_scale_m_, config_.gain);
}

void FetchExpert::Act(int /*lane*/, const float* obs, int module, const float* goal,
                      engine::ActMode /*mode*/, engine::Rng& /*rng*/, float* action) {
  const View v(obs, slots_);
  const Plan& plan = plans_[module];
  const arm::Vec3d g = Read3(goal + layout_.goal_offset(module));
  if (episode_step_++ == 0) rest_z_m_ = v.object[plan.object][2];  // resting on the table
  ++steps_in_phase_;
  arm::Action a = {0, 0, 0, 0};
  if (plan.skill == Skill::kReach) a = Reach(v, g);
  if (plan.skill == Skill::kCarry || plan.skill == Skill::kStack) a = Carry(v, plan, g);
  for (int i = 0; i < 4; ++i) action[i] = static_cast<float>(a[i]);
}

// Straight to the goal with the fingers open, except that a low goal is approached from above
// (a cube may sit under it or on the way; open fingers straddle it).
arm::Action FetchExpert::Reach(const View& v, const arm::Vec3d& goal) {
  arm::Vec3d target = goal;
  const double safe_z = rest_z_m_ + config_.transit_height_m;
  if (DistanceXY(v.grip, goal) > 0.02) target[2] = std::max(goal[2], safe_z);
  return Toward(v.grip, target, kOpen);
}

// Grasp from above, carry the cube to its target (over the other cubes), then hold it there
// (Push, Pick & Place) or set it down on cube 2, let go and back away upwards (Stack).
arm::Action FetchExpert::Carry(const View& v, const Plan& plan, const arm::Vec3d& goal) {
  const arm::Vec3d place = CarryPlace(v, plan, goal);
  // Transitions first, so that a phase's first action is taken in the step it begins.
  AdvanceCarryPhase(v, plan, place);
  last_cube_m_ = v.object[plan.object];
  return CarryAction(v, plan, place);
}

// The cube's final centre: the goal (never below the table), or resting centred on cube 2.
arm::Vec3d FetchExpert::CarryPlace(const View& v, const Plan& plan, const arm::Vec3d& goal) const {
  arm::Vec3d place = goal;
  place[2] = std::max(goal[2], rest_z_m_);
  if (plan.skill == Skill::kStack) {
    const arm::Vec3d& bottom = v.object[1];
    place = {bottom[0], bottom[1], bottom[2] + cube_size_m_ + 0.002};
  } else {
    const arm::Vec3d beside = BesideOthers(v, plan.object, place);
    if (Distance(beside, goal) < 0.045) place = beside;
  }
  return place;
}

void FetchExpert::AdvanceCarryPhase(const View& v, const Plan& plan, const arm::Vec3d& place) {
  const arm::Vec3d& cube = v.object[plan.object];
  const arm::Vec3d& grip = v.grip;
  const bool stack = plan.skill == Skill::kStack;
  switch (phase_) {
    case Phase::kApproach:
      if (DistanceXY(grip, cube) < 0.01 && grip[2] < cube[2] + config_.hover_m + 0.015 &&
          v.opening_m > cube_size_m_ + 0.02) {
        Next(Phase::kDescend);
      }
      break;
    case Phase::kDescend:
      if (Distance(grip, cube) < 0.008 || steps_in_phase_ > 8) Next(Phase::kGrasp);
      break;
    case Phase::kGrasp:
      if (steps_in_phase_ > config_.close_steps) {
        // Fingers that met each other missed the cube: try again (twice at most).
        const bool missed = v.opening_m < kMissedOpening_m;
        Next(missed && regrasps_++ < 2 ? Phase::kApproach : Phase::kCarry);
      }
      break;
    case Phase::kCarry:
      if (Distance(grip, cube) > kDroppedDistance_m && regrasps_++ < 2) {
        Next(Phase::kApproach);
      } else if (stack && DistanceXY(cube, place) < 0.006 && std::abs(cube[2] - place[2]) < 0.006 &&
                 Distance(cube, last_cube_m_) < 0.002) {
        // Let go only of a cube at rest on cube 2: released moving, it slides off.
        Next(Phase::kRelease);
        hold_m_ = grip;
      }
      break;
    case Phase::kRelease:
      // Open enough to let go of (and not drag) the cube.
      if (v.opening_m > cube_size_m_ + 0.015 || steps_in_phase_ > 5) {
        Next(Phase::kRetreat);
        hold_m_ = {hold_m_[0], hold_m_[1], cube[2] + config_.retreat_m};
      }
      break;
    case Phase::kRetreat:
      break;
  }
}

arm::Action FetchExpert::CarryAction(const View& v, const Plan& plan,
                                     const arm::Vec3d& place) const {
  const arm::Vec3d& cube = v.object[plan.object];
  const arm::Vec3d& grip = v.grip;
  switch (phase_) {
    case Phase::kApproach:
      return Toward(grip, {cube[0], cube[1], cube[2] + config_.hover_m}, kOpen);
    case Phase::kDescend:
      return Toward(grip, cube, kOpen);
    case Phase::kGrasp:
      return Toward(grip, cube, kClose);
    case Phase::kCarry: {
      arm::Vec3d target = place;
      // Sideways only with the cube's bottom above the other cubes' tops: lift first rather than
      // swing into one.
      if (DistanceXY(cube, place) > 0.02) {
        const double transit_z = rest_z_m_ + config_.transit_height_m;
        target[2] = std::max(place[2], transit_z);
        if (cube[2] < transit_z - 0.01 && NearOther(v, plan.object, target)) {
          target[0] = cube[0];
          target[1] = cube[1];
        }
      }
      // Move the grip by the cube's error: the grasp offset stays what it is.
      const arm::Vec3d grip_target = {grip[0] + target[0] - cube[0], grip[1] + target[1] - cube[1],
                                      grip[2] + target[2] - cube[2]};
      return Toward(grip, grip_target, kClose);
    }
    case Phase::kRelease:
      return Toward(grip, hold_m_, kOpen);
    case Phase::kRetreat:
      return Toward(grip, hold_m_, kOpen);
  }
  return {0, 0, 0, 0};
}

void FetchExpert::RecordSelfEvaluation(int module, bool success) {
  ++attempts_[module];
  successes_[module] += success ? 1 : 0;
}

void FetchExpert::Store(const engine::Episode& /*episode*/) { ++stored_episodes_; }

void FetchExpert::TrainCycle(std::vector<float>& metrics) {
  metrics.assign(1, static_cast<float>(stored_episodes_));
}

engine::CurriculumState FetchExpert::Curriculum() const {
  engine::CurriculumState state;
  const size_t n = plans_.size();
  for (size_t m = 0; m < n; ++m) {
    state.competence.push_back(attempts_[m] ? float(successes_[m]) / attempts_[m] : 0.0f);
  }
  state.learning_progress.assign(n, 0.0f);
  state.probability.assign(n, 1.0f / n);
  return state;
}

}  // namespace im3hrl::sim::task
