// algorithms/agents/random_agent.h — PLACEHOLDER agent: uniform random actions, learns nothing.
// It keeps the real module-selection machinery (competence queues, LP/CLP probabilities), so
// the whole pipeline — selection, self-evaluation, curriculum traces, result files — runs end
// to end with it; it stays as a fast fixture for engine tests and as a chance-level baseline.
#pragma once

#include "algorithms/curriculum/module_selector.h"
#include "engine/core/agent.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::agents {

struct RandomAgentConfig {
  curriculum::ModuleSelectorConfig selector;

  template <typename V>
  void Visit(V& v) {
    selector.Visit(v);  // the selector's keys sit directly in the method table
  }
  void Validate() const { selector.Validate(); }
};

class RandomAgent : public engine::Agent {
 public:
  RandomAgent(const RandomAgentConfig& config, const engine::EnvLayout& layout);

  int SelectModule(engine::Rng& rng) override { return selector_.Sample(rng); }
  int PrepareLanes(int lanes) override { return lanes; }  // acting uses no buffers
  void Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
           engine::Rng& rng, float* action) override;
  void RecordSelfEvaluation(int module, bool success) override {
    selector_.Record(module, success);
  }
  void Store(const engine::Episode& episode) override;
  void EndRolloutCall() override { selector_.Update(); }
  void TrainCycle(std::vector<float>& metrics) override;
  engine::CurriculumState Curriculum() const override;
  // The stored-episode count and the competence queues.
  void ArchiveState(engine::StateArchive& a) override;

  std::vector<std::string> TrainMetricNames() const override { return {"stored_episodes"}; }

 private:
  int action_dim_;
  curriculum::ModuleSelector selector_;
  int64_t stored_episodes_ = 0;
};

}  // namespace im3hrl::algorithms::agents
