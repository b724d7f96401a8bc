#include "sim/task/modular_fetch_task.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "sim/task/placements.h"

namespace im3hrl::sim::task {
namespace {

using engine::Require;

Eigen::Vector3d V(const arm::Vec3d& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
Eigen::Matrix3d M(const std::array<double, 9>& m) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
}

const Eigen::Vector3d kParkedObject2(0.025, 0.025, 0.025);  // reference Q1: never placed

// Start positions of the distractors (as the reference code); distractors 5–7 (N > 8 in the
// reference, which stacks them on distractor 2) get their own spots so that the collision check
// holds.
const Eigen::Vector2d kDistractorStart[] = {{1.8, 1.0}, {1.8, 0.8}, {1.9, 0.9}, {1.9, 0.7},
                                            {2.0, 0.8}, {2.0, 1.0}, {2.0, 0.6}};
constexpr int kMaxDistractors = 7;

const std::vector<std::string> kV5Modules = {"reach", "push", "pick_place", "stack"};
const std::vector<std::string> kV3Modules = {"reach", "push", "pick_place_above", "push_cube3"};

}  // namespace

Eigen::Vector3d MatToEuler(const Eigen::Matrix3d& m) {
  constexpr double kEps4 = std::numeric_limits<double>::epsilon() * 4.0;
  const double cy = std::sqrt(m(2, 2) * m(2, 2) + m(1, 2) * m(1, 2));
  Eigen::Vector3d euler;
  if (cy > kEps4) {
    euler.z() = -std::atan2(m(0, 1), m(0, 0));
    euler.y() = -std::atan2(-m(0, 2), cy);
    euler.x() = -std::atan2(m(1, 2), m(2, 2));
  } else {
    euler.z() = -std::atan2(-m(1, 0), m(1, 1));
    euler.y() = -std::atan2(-m(0, 2), cy);
    euler.x() = 0.0;
  }
  return euler;
}

int ModularFetchConfig::num_distractors() const {
  return static_cast<int>(std::count(modules.begin(), modules.end(), "distractor"));
}

void ModularFetchConfig::Validate() const {
  const Variant resolved = variant;
  const std::vector<std::string>& known = resolved == Variant::kV5 ? kV5Modules : kV3Modules;
  Require(!modules.empty(), "modules", "[]", "must list at least one module");
  size_t next = 0;  // achievable modules keep the reference's order, then distractors
  bool seen_distractor = false;
  for (const std::string& m : modules) {
    if (m == "distractor") {
      Require(resolved == Variant::kV5, "modules", m, "the v3 variant has no distractor modules");
      seen_distractor = true;
      continue;
    }
    const auto it = std::find(known.begin(), known.end(), m);
    std::string names;
    for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
    Require(it != known.end(), "modules", m,
            "unknown module; the " + std::string(engine::ChoiceName(variant, kVariantNames)) +
                " variant has " + names + " and distractor");
    Require(!seen_distractor, "modules", m, "achievable modules come before distractors");
    const size_t index = static_cast<size_t>(it - known.begin());
    Require(index >= next, "modules", m,
            "listed twice or out of order (the order is " + names + ")");
    next = index + 1;
  }
  const int d = num_distractors();
  Require(d == 0 || (d >= 4 && d <= kMaxDistractors), "modules", std::to_string(d) + " distractors",
          "the observation layout exists for 0 or 4 to 7 distractors (reference: N = 4 or 8; "
          "5 to 7 modules crash the original)");
  Require(episode_steps >= 1, "episode_steps", episode_steps, "must be at least 1");
  Require(distance_threshold_m > 0, "distance_threshold_m", distance_threshold_m, "must be > 0");
  Require(stack_clearance >= 0, "stack_clearance", stack_clearance, "must be >= 0");
  Require(target_range_m > 0, "target_range_m", target_range_m, "must be > 0");
  Require(object_range_m > 0, "object_range_m", object_range_m, "must be > 0");
  Require(min_separation_m >= 0 && min_separation_m < object_range_m, "min_separation_m",
          min_separation_m, "must be in [0, object_range_m)");
  Require(distractor_sigma_m >= 0, "distractor_sigma_m", distractor_sigma_m, "must be >= 0");
  Require(distractor_clearance_m >= 0, "distractor_clearance_m", distractor_clearance_m,
          "must be >= 0");
  Require(distractor_reset_walk_steps >= 0, "distractor_reset_walk_steps",
          distractor_reset_walk_steps, "must be >= 0");
  for (size_t i = 0; i < perturbation.size(); ++i) {
    const std::string& object = perturbation[i].object;
    bool known_object =
        object == "cube1" || object == "cube2" || (resolved == Variant::kV3 && object == "cube3");
    for (int k = 1; k <= d; ++k) known_object |= object == "distractor" + std::to_string(k);
    Require(known_object, "perturbation[" + std::to_string(i) + "].object", object,
            "must name a cube of this variant (cube1, cube2" +
                std::string(resolved == Variant::kV3 ? ", cube3" : "") +
                ") or an existing distractorK");
  }
}

ModularFetchTask::ModularFetchTask(const ModularFetchConfig& config, const arm::FetchArmConfig& arm,
                                   const Eigen::Vector3d& g0)
    : config_(config), env_step_s_(arm.env_step_s()), cube_size_m_(arm.cube_size_m()), g0_(g0) {
  config_.Validate();
  num_distractors_ = config_.num_distractors();
  num_cubes_ = config_.num_simulated_cubes();
  for (const PerturbationConfig& p : config_.perturbation) {
    perturbed_objects_.push_back(PerturbedObject(p.object));
  }
  const int virtual_objects = std::max(0, num_distractors_ - 1);
  layout_.obs_dim = 55 + 3 * virtual_objects;
  layout_.action_dim = 4;
  layout_.episode_steps = config_.episode_steps;
  int distractor = 0;
  for (const std::string& name : config_.modules) {
    engine::ModuleInfo info;
    info.goal_dim = 3;
    info.ag_offset = layout_.ag_dim;
    info.ag_dim = 3;
    Module module{Kind::kReach, -1};
    if (name == "push") module = {Kind::kPush, 0};
    if (name == "pick_place") module = {Kind::kPickPlace, 0};
    if (name == "stack") {
      module = {Kind::kStack, 0};
      info.ag_dim = 6;  // cube 1, then the gripper (reference: 6-D achieved goal)
    }
    if (name == "pick_place_above") module = {Kind::kPickPlaceAbove, 0};
    if (name == "push_cube3") module = {Kind::kPushCube3, 2};
    info.name = name;
    if (name == "distractor") {
      ++distractor;
      module = {Kind::kDistractor, 1 + distractor};
      info.name = "distractor" + std::to_string(distractor);
      info.achievable = false;
    }
    layout_.ag_dim += info.ag_dim;
    layout_.modules.push_back(info);
    modules_.push_back(module);
  }
  distractors_.assign(num_distractors_, Eigen::Vector3d::Zero());
  shifts_.assign(3 + virtual_objects, Eigen::Vector3d::Zero());
}

int ModularFetchTask::obs_object(int k) const { return k <= 2 ? 3 + 3 * k : 12 + 3 * (k - 3); }

std::vector<arm::CubePlacement> ModularFetchTask::SampleCubePlacement(engine::Rng& rng) const {
  return SampleCubePlacements({g0_.x(), g0_.y(), g0_.z()}, num_cubes_, config_.object_range_m,
                              config_.min_separation_m, rng);
}

bool ModularFetchTask::TooClose(const Eigen::Vector2d& candidate, int self,
                                const arm::ArmObservation& scene) const {
  const double r = config_.distractor_clearance_m;
  for (const arm::CubeKinematics& cube : scene.cubes) {
    if ((candidate - V(cube.position_m).head<2>()).norm() < r) return true;
  }
  for (int k = 0; k < num_distractors_; ++k) {
    if (k != self && (candidate - distractors_[k].head<2>()).norm() < r) return true;
  }
  return false;
}

void ModularFetchTask::ResetDistractors(engine::Rng& rng, const arm::ArmObservation& scene) {
  for (int k = 0; k < num_distractors_; ++k) {
    const double nx = rng.Uniform(-0.01, 0.01);
    const double ny = rng.Uniform(-0.02, 0.02);
    distractors_[k] = Eigen::Vector3d(kDistractorStart[k].x() + nx, kDistractorStart[k].y() + ny,
                                      config_.height_offset_m);
  }
  for (int s = 0; s < config_.distractor_reset_walk_steps; ++s) WalkDistractors(rng, scene);
}

void ModularFetchTask::WalkDistractors(engine::Rng& rng, const arm::ArmObservation& scene) {
  for (int k = 0; k < num_distractors_; ++k) {
    // The reference draws candidates until one is clear of every other cube, 99 tries at most.
    for (int attempt = 0; attempt < 99; ++attempt) {
      const double dx = rng.Normal(0.0, config_.distractor_sigma_m);
      const double dy = rng.Normal(0.0, config_.distractor_sigma_m);
      const Eigen::Vector2d candidate = distractors_[k].head<2>() + Eigen::Vector2d(dx, dy);
      if (!TooClose(candidate, k, scene)) {
        distractors_[k].head<2>() = candidate;
        break;
      }
    }
  }
}

int ModularFetchTask::PerturbedObject(const std::string& name) {
  // Validate() admitted only these two forms.
  if (name.rfind("cube", 0) == 0) return std::stoi(name.substr(4)) - 1;
  return 1 + std::stoi(name.substr(10));
}

void ModularFetchTask::SetEpisode(int64_t training_episode) {
  for (Eigen::Vector3d& s : shifts_) s.setZero();
  for (size_t i = 0; i < config_.perturbation.size(); ++i) {
    const PerturbationConfig& p = config_.perturbation[i];
    if (!p.ActiveAt(training_episode)) continue;
    shifts_[perturbed_objects_[i]] += Eigen::Vector3d(p.shift[0], p.shift[1], p.shift[2]);
  }
}

Eigen::Vector3d ModularFetchTask::PerceivedShift(int object) const { return shifts_[object]; }

void ModularFetchTask::Observe(const arm::ArmObservation& scene, float* obs) const {
  const Eigen::Vector3d grip = V(scene.grip_position_m);
  const Eigen::Vector3d grip_velp = V(scene.grip_velocity_mps) * env_step_s_;
  const int objects = 3 + std::max(0, num_distractors_ - 1);
  // Object k's position as perceived: its perturbation shift applied (rotations and velocities
  // are never shifted).
  auto position = [&](int k) -> Eigen::Vector3d {
    Eigen::Vector3d p;
    if (k < static_cast<int>(scene.cubes.size())) {
      p = V(scene.cubes[k].position_m);
    } else if (num_distractors_ > 0) {
      p = distractors_[k - 2];
    } else {
      p = kParkedObject2;
    }
    return p + PerceivedShift(k);
  };
  auto put = [&](int at, const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) obs[at + i] = static_cast<float>(v[i]);
  };
  put(0, grip);
  for (int k = 0; k < objects; ++k) put(obs_object(k), position(k));
  const int base = 3 * (objects + 1);  // after every absolute position
  for (int k = 0; k < objects_with_features_; ++k) {
    const bool simulated = k < static_cast<int>(scene.cubes.size());
    put(base + 3 * k, position(k) - grip);
    // A kinematic distractor or the parked cube shows what a resting cube shows: identity
    // rotation and no velocity of its own (reference Q6).
    put(base + 9 + 3 * k,
        simulated ? MatToEuler(M(scene.cubes[k].rotation)) : Eigen::Vector3d::Zero());
    const Eigen::Vector3d velp = simulated
                                     ? Eigen::Vector3d(V(scene.cubes[k].velocity_mps) * env_step_s_)
                                     : Eigen::Vector3d::Zero();
    put(base + 18 + 3 * k, velp - grip_velp);
    put(base + 27 + 3 * k,
        simulated ? Eigen::Vector3d(V(scene.cubes[k].angular_velocity_radps) * env_step_s_)
                  : Eigen::Vector3d::Zero());
  }
  put(base + 36, grip_velp);
  obs[base + 39] = static_cast<float>(scene.finger_velocity_mps[0] * env_step_s_);
  obs[base + 40] = static_cast<float>(scene.finger_velocity_mps[1] * env_step_s_);
  obs[obs_finger(0)] = static_cast<float>(scene.finger_position_m[0]);
  obs[obs_finger(1)] = static_cast<float>(scene.finger_position_m[1]);
  IM3HRL_ASSERT(base + 43 == layout_.obs_dim, "observation layout");
}

void ModularFetchTask::AchievedGoal(const float* obs, float* ag) const {
  for (size_t m = 0; m < modules_.size(); ++m) {
    float* out = ag + layout_.modules[m].ag_offset;
    const int object = modules_[m].object;
    const float* source = object < 0 ? obs + obs_grip() : obs + obs_object(object);
    std::copy(source, source + 3, out);
    if (modules_[m].kind == Kind::kStack) std::copy(obs, obs + 3, out + 3);
  }
}

void ModularFetchTask::SampleGoal(int module, engine::Rng& rng, const float* obs,
                                  float* goal) const {
  const double tr = config_.target_range_m, h = config_.height_offset_m;
  double u[3];
  for (double& v : u) v = rng.Uniform(-1.0, 1.0);  // always three draws, whatever the module
  const Kind kind = modules_[module].kind;
  double xyz[3] = {g0_.x() + tr * u[0], g0_.y() + tr * u[1], h};
  if (kind == Kind::kReach || kind == Kind::kPickPlace) xyz[2] = h + (u[2] + 1.0) * 3.0 * tr / 2.0;
  if (kind == Kind::kStack) xyz[2] = h + cube_size_m_;  // one cube above cube 2
  if (kind == Kind::kPickPlaceAbove) xyz[2] = h + (u[2] + 1.25) * 0.45 / 2.25;
  for (int i = 0; i < 3; ++i) goal[i] = static_cast<float>(xyz[i]);
  TrackGoal(module, obs, goal);
}

void ModularFetchTask::TrackGoal(int module, const float* obs, float* goal) const {
  const Kind kind = modules_[module].kind;
  if (kind == Kind::kStack || kind == Kind::kPickPlaceAbove) {
    const float* cube2 = obs + obs_object(1);  // the goal's xy follows cube 2 (reference Q2)
    goal[0] = cube2[0];
    goal[1] = cube2[1];
  }
}

void ModularFetchTask::GoalMap(int module, const float* obs, float* offset, float* scale) const {
  // SampleGoal's arithmetic, term by term: xy = g0 ± tr; z by module kind.
  const double tr = config_.target_range_m, h = config_.height_offset_m;
  double o[3] = {g0_.x(), g0_.y(), h}, k[3] = {tr, tr, 0.0};
  const Kind kind = modules_[module].kind;
  if (kind == Kind::kReach || kind == Kind::kPickPlace) {
    o[2] = h + 1.5 * tr;  // h + (u + 1)·3tr/2
    k[2] = 1.5 * tr;
  }
  if (kind == Kind::kStack) o[2] = h + cube_size_m_;
  if (kind == Kind::kPickPlaceAbove) {
    o[2] = h + 1.25 * 0.45 / 2.25;  // h + (u + 1.25)·0.45/2.25
    k[2] = 0.45 / 2.25;
  }
  if (kind == Kind::kStack || kind == Kind::kPickPlaceAbove) {
    const float* cube2 = obs + obs_object(1);  // the xy follow cube 2, whatever u says
    o[0] = cube2[0];
    o[1] = cube2[1];
    k[0] = k[1] = 0.0;
  }
  for (int i = 0; i < 3; ++i) {
    offset[i] = static_cast<float>(o[i]);
    scale[i] = static_cast<float>(k[i]);
  }
}

float ModularFetchTask::Reward(int module, const float* ag, const float* goal) const {
  const float* a = ag + layout_.modules[module].ag_offset;
  auto distance = [&](const float* p) {
    const double dx = double(p[0]) - goal[0], dy = double(p[1]) - goal[1],
                 dz = double(p[2]) - goal[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  const double eps = config_.distance_threshold_m;
  bool success = distance(a) <= eps;
  if (modules_[module].kind == Kind::kStack) {
    success = success && distance(a + 3) >= config_.stack_clearance * eps;
  }
  return success ? 0.0f : -1.0f;
}

}  // namespace im3hrl::sim::task
