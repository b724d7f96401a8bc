// tests/engine/fake_agent.h — a tiny engine::Agent for engine tests, with no learner.
// With probability `epsilon` an action is uniform in [−1, 1]², otherwise it steps the observed
// point (obs[0:2]) straight toward the module's goal (FakeEnv: 0.1 per unit action). Modules
// are drawn uniformly ("uniform") or always module 0 ("first"). Competence is the running
// self-evaluation success rate; it learns nothing. `nan_from_act` >= 0 makes every Act from that
// call on (counted over the agent's life) return NaN, as a diverged policy would;
// `bad_alloc_from_act` >= 0 makes that call throw std::bad_alloc, as running out of memory
// would. It counts what
// the trial loop feeds it, for tests to check.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/check.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/spec/spec_reader.h"

namespace im3hrl::engine::fake {

struct FakeAgentConfig {
  std::string selection = "uniform";  // "uniform" or "first"
  double epsilon = 1.0;               // probability of a random action
  int64_t nan_from_act = -1;          // -1: never
  int64_t bad_alloc_from_act = -1;    // -1: never

  template <typename V>
  void Visit(V& v) {
    v("selection", selection);
    v("epsilon", epsilon);
    v("nan_from_act", nan_from_act);
    v("bad_alloc_from_act", bad_alloc_from_act);
  }
  void Validate() const {
    Require(selection == "uniform" || selection == "first", "selection", selection,
            "must be \"uniform\" or \"first\"");
    Require(epsilon >= 0 && epsilon <= 1, "epsilon", epsilon, "must lie in [0, 1]");
    Require(nan_from_act >= -1, "nan_from_act", nan_from_act, "must be -1 or a call index");
  }
};

class FakeAgent : public Agent {
 public:
  FakeAgent(const FakeAgentConfig& config, const EnvLayout& layout)
      : config_(config),
        layout_(layout),
        attempts_(layout.num_modules(), 0),
        successes_(layout.num_modules(), 0) {
    config_.Validate();
  }

  int SelectModule(Rng& rng) override {
    if (config_.selection == "first") return 0;
    return static_cast<int>(rng.UniformInt(layout_.num_modules()));
  }
  // One lane (the default PrepareLanes): the counters below are kept in call order.
  void BeginEpisode(int /*lane*/, int /*module*/, ActMode /*mode*/) override { ++episodes_begun_; }
  void Act(int /*lane*/, const float* obs, int module, const float* goal, ActMode /*mode*/,
           Rng& rng, float* action) override {
    const int64_t call = acts_++;
    if (config_.bad_alloc_from_act >= 0 && call >= config_.bad_alloc_from_act) {
      throw std::bad_alloc();
    }
    if (config_.nan_from_act >= 0 && call >= config_.nan_from_act) {
      std::fill(action, action + layout_.action_dim, std::numeric_limits<float>::quiet_NaN());
      return;
    }
    const bool random = rng.Bernoulli(config_.epsilon);
    const float* g = goal + layout_.goal_offset(module);
    for (int i = 0; i < layout_.action_dim; ++i) {
      const double u = rng.Uniform(-1.0, 1.0);
      action[i] = static_cast<float>(random ? u : std::clamp((g[i] - obs[i]) / 0.1, -1.0, 1.0));
    }
  }
  void RecordSelfEvaluation(int module, bool success) override {
    ++attempts_[module];
    successes_[module] += success ? 1 : 0;
    ++self_evaluations_;
  }
  void Store(const Episode& episode) override {
    ++stored_;
    last_stored_ = episode;
  }
  void EndRolloutCall() override {}
  void TrainCycle(std::vector<float>& metrics) override {
    metrics.assign(1, static_cast<float>(stored_));
  }
  CurriculumState Curriculum() const override {
    CurriculumState state;
    const int n = layout_.num_modules();
    for (int m = 0; m < n; ++m) {
      state.competence.push_back(attempts_[m] ? float(successes_[m]) / attempts_[m] : 0.0f);
    }
    state.learning_progress.assign(n, 0.0f);
    state.probability.assign(n, config_.selection == "first" ? 0.0f : 1.0f / n);
    if (config_.selection == "first") state.probability[0] = 1.0f;
    return state;
  }
  std::vector<std::string> TrainMetricNames() const override { return MetricNames(); }
  static std::vector<std::string> MetricNames() { return {"stored_episodes"}; }

  int stored() const { return stored_; }
  int self_evaluations() const { return self_evaluations_; }
  int episodes_begun() const { return episodes_begun_; }
  const Episode& last_stored() const { return last_stored_; }

 private:
  FakeAgentConfig config_;
  EnvLayout layout_;
  std::vector<int> attempts_, successes_;
  int64_t acts_ = 0;
  int stored_ = 0, self_evaluations_ = 0, episodes_begun_ = 0;
  Episode last_stored_;
};

}  // namespace im3hrl::engine::fake
