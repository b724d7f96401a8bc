#include "algorithms/agents/ddpg_agent_core.h"

#include <algorithm>

#include "algorithms/learners/exploration.h"

namespace im3hrl::algorithms::agents {

void DdpgAgentCore::ArchiveCounters(engine::StateArchive& a) {
  a.Value("stored", stored_);
  a.Value("rollout_calls", rollout_calls_);
  a.Value("updates", updates_);
}

DdpgAgentCore::DdpgAgentCore(const LearnerConfig& config, const engine::AgentContext& context)
    : config_(config),
      schedule_(context.schedule),
      seed_(context.seed),
      threads_(context.threads),
      team_(context.team),
      action_dim_(context.env.layout().action_dim),
      num_modules_(context.env.layout().num_modules()),
      descriptors_(static_cast<size_t>(num_modules_) * num_modules_, 0.0f),
      lanes_(1) {
  for (int m = 0; m < num_modules_; ++m)
    descriptors_[static_cast<size_t>(m) * num_modules_ + m] = 1;
  const engine::EnvLayout& layout = context.env.layout();
  for (int m = 0; m < num_modules_; ++m) {
    const int offset = layout.goal_offset(m);
    goal_slots_.emplace_back(offset, offset + layout.modules[m].goal_dim);
  }
}

int DdpgAgentCore::PrepareLanes(int lanes) {
  lanes_.resize(std::max(lanes, 1));
  return static_cast<int>(lanes_.size());
}

learners::Ddpg DdpgAgentCore::NewLearner(const learners::DdpgDims& dims, int expert) const {
  engine::Rng init(seed_, "agent.init", static_cast<uint64_t>(expert));
  learners::Ddpg ddpg(config_.ddpg, dims, init);
  ddpg.set_threads(threads_);
  ddpg.set_team(team_);
  if (config_.mask_unselected_goals) {
    if (dims.descriptor != static_cast<int>(goal_slots_.size())) {
      throw engine::InputError(
          "mask_unselected_goals needs a learner with one goal slot per module (a modular "
          "goal and descriptor); this one has " +
          std::to_string(dims.descriptor) + " descriptor entries for " +
          std::to_string(goal_slots_.size()) + " modules");
    }
    ddpg.set_goal_mask(goal_slots_);
  }
  return ddpg;
}

void DdpgAgentCore::ActWithNoise(const learners::Ddpg& ddpg, int lane, const float* obs,
                                 const float* descriptor, const float* goal, engine::ActMode mode,
                                 engine::Rng& rng, float* action) {
  ddpg.Act(obs, descriptor, goal, action, lanes_[lane]);
  if (mode == engine::ActMode::kExploit) return;
  learners::AddExplorationNoise(config_.noise_eps, config_.random_eps, config_.ddpg.max_u, rng,
                                action, action_dim_);
}

}  // namespace im3hrl::algorithms::agents
