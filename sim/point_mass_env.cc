#include "sim/point_mass_env.h"

#include <algorithm>
#include <cmath>

#include "engine/check.h"

namespace im3hrl::sim {

using engine::Require;

void PointMassConfig::Validate() const {
  Require(!modules.empty(), "modules", "[]", "must list at least one module");
  for (const std::string& m : modules) {
    Require(m == "reach" || m == "distractor", "modules", m,
            "unknown module; the point-mass env has \"reach\" and \"distractor\"");
  }
  Require(episode_steps >= 1, "episode_steps", episode_steps, "must be at least 1");
  Require(step_m > 0, "step_m", step_m, "must be positive");
  Require(threshold_m > 0, "threshold_m", threshold_m, "must be positive");
  Require(goal_range_m > 0, "goal_range_m", goal_range_m, "must be positive");
  Require(distractor_walk_m >= 0, "distractor_walk_m", distractor_walk_m, "must be >= 0");
  const int distractors =
      static_cast<int>(std::count(modules.begin(), modules.end(), "distractor"));
  for (size_t i = 0; i < perturbation.size(); ++i) {
    const std::string& object = perturbation[i].object;
    bool known = object == "point";
    for (int k = 1; k <= distractors; ++k) known |= object == "distractor" + std::to_string(k);
    Require(known, "perturbation[" + std::to_string(i) + "].object", object,
            "must be \"point\" or \"distractorK\" for an existing distractor");
  }
}

PointMassEnv::PointMassEnv(const PointMassConfig& config) : config_(config) {
  config_.Validate();
  for (const std::string& m : config_.modules) num_distractors_ += m == "distractor";
  layout_.obs_dim = 2 + 2 * num_distractors_;
  layout_.action_dim = 2;
  layout_.episode_steps = config_.episode_steps;
  int distractor = 0;
  for (const std::string& m : config_.modules) {
    engine::ModuleInfo info;
    info.goal_dim = 2;
    info.ag_dim = 2;
    info.ag_offset = layout_.ag_dim;
    layout_.ag_dim += 2;
    if (m == "reach") {
      info.name = "reach";
      module_object_.push_back(0);
    } else {
      ++distractor;
      info.name = "distractor" + std::to_string(distractor);
      info.achievable = false;
      module_object_.push_back(distractor);
    }
    layout_.modules.push_back(info);
  }
  // Duplicate "reach" modules get numbered names so that result files stay unambiguous.
  int reach_count =
      static_cast<int>(std::count(config_.modules.begin(), config_.modules.end(), "reach"));
  if (reach_count > 1) {
    int k = 0;
    for (engine::ModuleInfo& info : layout_.modules) {
      if (info.name == "reach") info.name = "reach" + std::to_string(++k);
    }
  }
  distractors_.assign(2 * num_distractors_, 0.0);
  perceived_shift_.assign(2 * (1 + num_distractors_), 0.0);
}

void PointMassEnv::Reset(engine::Rng& rng, int64_t training_episode, float* obs) {
  x_ = rng.Uniform(-0.1, 0.1);
  y_ = rng.Uniform(-0.1, 0.1);
  for (int k = 0; k < num_distractors_; ++k) {
    distractors_[2 * k] = 3.0 + rng.Uniform(-0.1, 0.1);  // far outside the goal range
    distractors_[2 * k + 1] = rng.Uniform(-0.5, 0.5);
  }
  walk_rng_ = rng;  // the walk continues this episode's stream
  std::fill(perceived_shift_.begin(), perceived_shift_.end(), 0.0);
  for (const PerturbationConfig& p : config_.perturbation) {
    if (!p.ActiveAt(training_episode)) continue;
    const int object = p.object == "point" ? 0 : std::stoi(p.object.substr(10));
    perceived_shift_[2 * object] += p.shift[0];
    perceived_shift_[2 * object + 1] += p.shift[1];
  }
  Observe(obs);
}

void PointMassEnv::Step(const float* action, float* obs) {
  const double ax = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
  const double ay = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
  x_ = std::clamp(x_ + config_.step_m * ax, -1.0, 1.0);
  y_ = std::clamp(y_ + config_.step_m * ay, -1.0, 1.0);
  for (int k = 0; k < num_distractors_; ++k) {
    const double dx = walk_rng_.Normal(0.0, config_.distractor_walk_m);
    const double dy = walk_rng_.Normal(0.0, config_.distractor_walk_m);
    distractors_[2 * k] = std::clamp(distractors_[2 * k] + dx, 2.5, 3.5);
    distractors_[2 * k + 1] = std::clamp(distractors_[2 * k + 1] + dy, -1.0, 1.0);
  }
  Observe(obs);
}

void PointMassEnv::Observe(float* obs) const {
  obs[0] = static_cast<float>(x_ + perceived_shift_[0]);
  obs[1] = static_cast<float>(y_ + perceived_shift_[1]);
  for (int k = 0; k < num_distractors_; ++k) {
    obs[2 + 2 * k] = static_cast<float>(distractors_[2 * k] + perceived_shift_[2 + 2 * k]);
    obs[3 + 2 * k] = static_cast<float>(distractors_[2 * k + 1] + perceived_shift_[3 + 2 * k]);
  }
}

void PointMassEnv::SampleGoal(int /*module*/, engine::Rng& rng, float* goal) {
  goal[0] = static_cast<float>(rng.Uniform(-config_.goal_range_m, config_.goal_range_m));
  goal[1] = static_cast<float>(rng.Uniform(-config_.goal_range_m, config_.goal_range_m));
}

void PointMassEnv::AchievedGoal(const float* obs, float* ag) const {
  for (int m = 0; m < layout_.num_modules(); ++m) {
    const int object = module_object_[m];
    ag[2 * m] = obs[2 * object];
    ag[2 * m + 1] = obs[2 * object + 1];
  }
}

float PointMassEnv::Reward(int module, const float* ag, const float* goal) const {
  const float* achieved = ag + layout_.modules[module].ag_offset;
  const double dx = static_cast<double>(achieved[0]) - goal[0];
  const double dy = static_cast<double>(achieved[1]) - goal[1];
  return std::sqrt(dx * dx + dy * dy) <= config_.threshold_m ? 0.0f : -1.0f;
}

}  // namespace im3hrl::sim
