// algorithms/agents/flat_her_agent.h — HER+DDPG with a flat goal (the paper's "HER+DDPG" baseline).
// One UVFA policy on [o, g] where g holds a goal for every module at once (the union goal
// space, no module descriptor); the reward is earned only when the constraints of all modules
// hold (or the reference's concatenated-distance rule). Episodes all go to one buffer; HER
// relabels with the achieved goals of every module at a future step.
#pragma once

#include <string>
#include <vector>

#include "algorithms/agents/ddpg_agent_core.h"
#include "algorithms/agents/learner_common.h"
#include "algorithms/curriculum/module_selector.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/flat_replay.h"
#include "engine/core/agent.h"
#include "engine/core/state_archive.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::agents {

inline constexpr engine::Choice<replay::FlatReward> kFlatRewardNames[] = {
    {"all", replay::FlatReward::kAll}, {"concatenated", replay::FlatReward::kConcatenated}};

struct FlatHerConfig {
  replay::FlatReward flat_reward = replay::FlatReward::kAll;  // or kConcatenated (reference)
  double threshold_m = 0.05;                                  // for "concatenated"
  int window = 200;  // competence window (the reference's flat default)
  replay::ReplayConfig replay;
  LearnerConfig learner;

  template <typename V>
  void Visit(V& v) {
    v("flat_reward", flat_reward, kFlatRewardNames);
    v("threshold_m", threshold_m);
    v("window", window);
    replay.Visit(v);
    learner.Visit(v);
  }
  void Validate() const;
};

class FlatHerAgent : public engine::Agent {
 public:
  FlatHerAgent(const FlatHerConfig& config, const engine::AgentContext& context);

  int SelectModule(engine::Rng& rng) override;
  int PrepareLanes(int lanes) override { return core_.PrepareLanes(lanes); }
  void Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
           engine::Rng& rng, float* action) override;
  void RecordSelfEvaluation(int module, bool success) override {
    selector_.Record(module, success);
  }
  void Store(const engine::Episode& episode) override;
  void EndRolloutCall() override;
  void TrainCycle(std::vector<float>& metrics) override;
  bool UsesUnionGoals() const override { return true; }
  engine::CurriculumState Curriculum() const override;
  // Counters, DDPG, the flat replay and the competence queues.
  void ArchiveState(engine::StateArchive& a) override;

  std::vector<std::string> TrainMetricNames() const override { return MetricNames(); }
  static std::vector<std::string> MetricNames();

 private:
  FlatHerConfig config_;
  engine::EnvLayout layout_;
  DdpgAgentCore core_;
  learners::Ddpg ddpg_;
  replay::FlatReplay replay_;
  curriculum::ModuleSelector selector_;  // competence bookkeeping only; selection stays uniform
  replay::TransitionBatch batch_;
};

}  // namespace im3hrl::algorithms::agents
