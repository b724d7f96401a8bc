// tests/engine/fake_env.h — a tiny modular goal env for engine tests, with no simulator.
// A point on a plane reaching 2-D goals ("reach" modules) plus unreachable "distractor" modules:
// each distractor is a point parked at x = 3, out of the goal range [−0.8, 0.8]², so its goals
// are never achieved. A `perturbation` entry shifts the perceived "point" or "distractorK" from a
// training episode on. obs = [point x, y, distractor_1 x, y, ...]; action = 2-D step in [−1, 1]
// times 0.1. The env never checks its actions: a NaN action reaches the observation, so the
// engine's own checks are what tests see.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/spec/spec_reader.h"

namespace im3hrl::engine::fake {

struct FakePerturbation {
  int64_t at_episode = 0;
  std::string object;
  std::vector<double> shift;  // x, y (a third entry is ignored)

  template <typename V>
  void Visit(V& v) {
    v("at_episode", at_episode, kRequired);
    v("object", object, kRequired);
    v("shift", shift, kRequired);
  }
  void Validate() const {
    Require(shift.size() >= 2, "shift", shift.size(), "needs at least x and y");
  }
};

struct FakeEnvConfig {
  std::vector<std::string> modules = {"reach", "distractor"};
  int episode_steps = 50;
  double threshold = 0.05;  // success distance
  std::vector<FakePerturbation> perturbation;

  template <typename V>
  void Visit(V& v) {
    v("modules", modules);
    v("episode_steps", episode_steps);
    v("threshold", threshold);
    v("perturbation", perturbation);
  }
  int num_distractors() const {
    return static_cast<int>(std::count(modules.begin(), modules.end(), "distractor"));
  }
  void Validate() const {
    Require(!modules.empty(), "modules", "[]", "must list at least one module");
    for (const std::string& m : modules) {
      Require(m == "reach" || m == "distractor", "modules", m,
              "unknown module; the fake env has \"reach\" and \"distractor\"");
    }
    Require(episode_steps >= 1, "episode_steps", episode_steps, "must be at least 1");
    Require(threshold > 0, "threshold", threshold, "must be positive");
    for (size_t i = 0; i < perturbation.size(); ++i) {
      const std::string& object = perturbation[i].object;
      bool known = object == "point";
      for (int k = 1; k <= num_distractors(); ++k)
        known |= object == "distractor" + std::to_string(k);
      Require(known, "perturbation[" + std::to_string(i) + "].object", object,
              "must be \"point\" or \"distractorK\" for an existing distractor");
    }
  }
};

class FakeEnv final : public ModularGoalEnv {
 public:
  explicit FakeEnv(const FakeEnvConfig& config = {}) : config_(config) {
    config_.Validate();
    const int distractors = config_.num_distractors();
    layout_.obs_dim = 2 + 2 * distractors;
    layout_.action_dim = 2;
    layout_.episode_steps = config_.episode_steps;
    int distractor = 0;
    for (const std::string& m : config_.modules) {
      ModuleInfo info;
      info.goal_dim = 2;
      info.ag_dim = 2;
      info.ag_offset = layout_.ag_dim;
      layout_.ag_dim += 2;
      info.name = m == "reach" ? "reach" : "distractor" + std::to_string(++distractor);
      info.achievable = m == "reach";
      object_.push_back(m == "reach" ? 0 : distractor);
      layout_.modules.push_back(info);
    }
    position_.assign(2 * (1 + distractors), 0.0);
    shift_.assign(position_.size(), 0.0);
  }

  const EnvLayout& layout() const override { return layout_; }

  void Reset(Rng& rng, int64_t training_episode, float* obs) override {
    position_[0] = rng.Uniform(-0.1, 0.1);
    position_[1] = rng.Uniform(-0.1, 0.1);
    for (size_t k = 1; k < position_.size() / 2; ++k) {
      position_[2 * k] = 3.0;
      position_[2 * k + 1] = static_cast<double>(k);
    }
    std::fill(shift_.begin(), shift_.end(), 0.0);
    for (const FakePerturbation& p : config_.perturbation) {
      if (training_episode < p.at_episode) continue;
      const int object = p.object == "point" ? 0 : std::stoi(p.object.substr(10));
      shift_[2 * object] += p.shift[0];
      shift_[2 * object + 1] += p.shift[1];
    }
    Observe(obs);
  }

  void Step(const float* action, float* obs) override {
    for (int i = 0; i < 2; ++i) {
      const double a = std::clamp(static_cast<double>(action[i]), -1.0, 1.0);
      position_[i] = std::clamp(position_[i] + 0.1 * a, -1.0, 1.0);
    }
    Observe(obs);
  }

  void SampleGoal(int /*module*/, Rng& rng, float* goal) override {
    goal[0] = static_cast<float>(rng.Uniform(-0.8, 0.8));
    goal[1] = static_cast<float>(rng.Uniform(-0.8, 0.8));
  }

  void AchievedGoal(const float* obs, float* ag) const override {
    for (int m = 0; m < layout_.num_modules(); ++m) {
      ag[2 * m] = obs[2 * object_[m]];
      ag[2 * m + 1] = obs[2 * object_[m] + 1];
    }
  }

  float Reward(int module, const float* ag, const float* goal) const override {
    const float* achieved = ag + layout_.modules[module].ag_offset;
    const double dx = static_cast<double>(achieved[0]) - goal[0];
    const double dy = static_cast<double>(achieved[1]) - goal[1];
    return std::sqrt(dx * dx + dy * dy) <= config_.threshold ? 0.0f : -1.0f;
  }

 private:
  void Observe(float* obs) const {
    for (size_t i = 0; i < position_.size(); ++i) {
      obs[i] = static_cast<float>(position_[i] + shift_[i]);
    }
  }

  FakeEnvConfig config_;
  EnvLayout layout_;
  std::vector<int> object_;       // per module: 0 = the point, k = distractor k
  std::vector<double> position_;  // x, y per object
  std::vector<double> shift_;     // perceived shift per object this episode
};

}  // namespace im3hrl::engine::fake
