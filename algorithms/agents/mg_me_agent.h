// algorithms/agents/mg_me_agent.h — MG-ME: multi-goal module experts (as the reference code).
// One DDPG expert per module, all fed from the same module buffers. Each epoch trains one
// expert, on its own module's buffer only, while the rollouts pursue that expert's module
// (the reference pins the worker's selection to it). Experts are chosen in turn (epoch mod N,
// "cycle") or by learning progress ("lp" — with the LP probabilities actually used, unlike the
// released code, whose LP branch computes them and then draws uniformly). Evaluation and
// self-evaluation use the expert of each episode's module.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "algorithms/agents/ddpg_agent_core.h"
#include "algorithms/agents/learner_common.h"
#include "algorithms/curriculum/module_selector.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/agent.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::agents {

enum class ExpertSelection { kCycle, kLp };
inline constexpr engine::Choice<ExpertSelection> kExpertSelectionNames[] = {
    {"cycle", ExpertSelection::kCycle}, {"lp", ExpertSelection::kLp}};

struct MgMeConfig {
  ExpertSelection expert_selection = ExpertSelection::kCycle;
  curriculum::ModuleSelectorConfig selector;  // competence and LP (and p for "lp")
  replay::ReplayConfig replay;
  LearnerConfig learner;

  template <typename V>
  void Visit(V& v) {
    v("expert_selection", expert_selection, kExpertSelectionNames);
    selector.Visit(v);
    replay.Visit(v);
    learner.Visit(v);
  }
  void Validate() const;
};

class MgMeAgent : public engine::Agent {
 public:
  MgMeAgent(const MgMeConfig& config, const engine::AgentContext& context);

  int SelectModule(engine::Rng& /*rng*/) override { return expert_; }
  int PrepareLanes(int lanes) override { return core_.PrepareLanes(lanes); }
  void Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
           engine::Rng& rng, float* action) override;
  void RecordSelfEvaluation(int module, bool success) override {
    selector_.Record(module, success);
  }
  void Store(const engine::Episode& episode) override;
  void EndRolloutCall() override;
  void TrainCycle(std::vector<float>& metrics) override;
  engine::CurriculumState Curriculum() const override;
  // Counters, the current expert, every expert's DDPG, replay and selector.
  void ArchiveState(engine::StateArchive& a) override;

  std::vector<std::string> TrainMetricNames() const override { return MetricNames(); }
  static std::vector<std::string> MetricNames();

  int current_expert() const { return expert_; }
  const learners::Ddpg& expert(int module) const { return *experts_[module]; }

 private:
  void ChooseNextExpert();

  MgMeConfig config_;
  engine::EnvLayout layout_;
  ExpertSelection expert_selection_;
  DdpgAgentCore core_;
  std::vector<std::unique_ptr<learners::Ddpg>> experts_;
  replay::ModuleReplay replay_;
  curriculum::ModuleSelector selector_;
  replay::TransitionBatch batch_;
  int expert_ = 0;
  int64_t cycles_ = 0, epochs_ = 0;
};

}  // namespace im3hrl::algorithms::agents
