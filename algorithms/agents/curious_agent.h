// algorithms/agents/curious_agent.h — CURIOUS (M-UVFA + learning-progress curriculum) and M-UVFA.
// One modular UVFA policy (DDPG on [o, one-hot module, modular goal]) learns every module.
// Module selection follows learning progress measured on noise-free self-evaluation rollouts
// (p_LP, eq. 9; or p_CLP, eq. 10), and replay samples each module's buffer in proportion to the
// same progress signal, substituting the module (cross-module learning) on HER-relabeled
// transitions (as the reference code). "m_uvfa" is the same learner with uniform selection and
// replay. One cycle: `updates` DDPG steps on workers × batch_size transitions, gradients summed
// over workers, then one Polyak target update.
#pragma once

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

// Module weights in replay: |LP| (CURIOUS), (1 − C)·|LP| (IM3HRL) or none (uniform, M-UVFA).

struct CuriousConfig {
  curriculum::ModuleSelectorConfig selector;  // selection ("lp", "clp", "random"), epsilon, window
  curriculum::ReplayModules replay_modules = curriculum::ReplayModules::kLp;  // replay proportions
  replay::ReplayConfig replay;
  LearnerConfig learner;  // noise, normaliser samples, ddpg.*

  template <typename V>
  void Visit(V& v) {
    selector.Visit(v);
    v("replay_modules", replay_modules, curriculum::kReplayModulesNames);
    replay.Visit(v);
    learner.Visit(v);
  }
  void Validate() const;
};

// The same learner with uniform module selection and uniform replay proportions.
struct MuvfaConfig : CuriousConfig {
  MuvfaConfig() {
    selector.selection = curriculum::Selection::kRandom;
    replay_modules = curriculum::ReplayModules::kUniform;
  }
};

class CuriousAgent : public engine::Agent {
 public:
  CuriousAgent(const CuriousConfig& config, const engine::AgentContext& context);

  int SelectModule(engine::Rng& rng) override { return selector_.Sample(rng); }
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
  std::vector<std::string> TrainMetricNames() const override { return MetricNames(); }
  static std::vector<std::string> MetricNames();
  // Counters, DDPG (networks, optimisers, normalisers), replay and selector.
  void ArchiveState(engine::StateArchive& a) override;

  const replay::ModuleReplay& replay() const { return replay_; }
  learners::Ddpg& ddpg() { return ddpg_; }

 private:
  CuriousConfig config_;
  engine::EnvLayout layout_;
  curriculum::ReplayModules replay_modules_;
  DdpgAgentCore core_;
  learners::Ddpg ddpg_;
  replay::ModuleReplay replay_;
  curriculum::ModuleSelector selector_;
  replay::TransitionBatch batch_;
};

}  // namespace im3hrl::algorithms::agents
