#include "algorithms/agents/ddpg_agent_core.h"

#include <algorithm>

#include "algorithms/learners/exploration.h"
#include "engine/hdf5_util.h"

namespace im3hrl::algorithms::agents {

void DdpgAgentCore::SaveCounters(hid_t group) const {
  engine::h5::WriteAttribute(group, "stored", stored_);
  engine::h5::WriteAttribute(group, "rollout_calls", rollout_calls_);
  engine::h5::WriteAttribute(group, "updates", updates_);
}

void DdpgAgentCore::LoadCounters(hid_t group) {
  stored_ = engine::h5::ReadInt64Attribute(group, "stored");
  rollout_calls_ = engine::h5::ReadInt64Attribute(group, "rollout_calls");
  updates_ = engine::h5::ReadInt64Attribute(group, "updates");
}

DdpgAgentCore::DdpgAgentCore(const LearnerConfig& config, const engine::AgentContext& context)
    : config_(config),
      schedule_(context.schedule),
      seed_(context.seed),
      threads_(context.threads),
      action_dim_(context.env.layout().action_dim),
      descriptor_(context.env.layout().num_modules(), 0.0f) {}

learners::Ddpg DdpgAgentCore::NewLearner(const learners::DdpgDims& dims, int expert) const {
  engine::Rng init(seed_, "agent.init", static_cast<uint64_t>(expert));
  learners::Ddpg ddpg(config_.ddpg, dims, init);
  ddpg.set_threads(threads_);
  return ddpg;
}

const float* DdpgAgentCore::Descriptor(int module) {
  std::fill(descriptor_.begin(), descriptor_.end(), 0.0f);
  descriptor_[module] = 1.0f;
  return descriptor_.data();
}

void DdpgAgentCore::ActWithNoise(learners::Ddpg& ddpg, const float* obs, const float* descriptor,
                                 const float* goal, engine::ActMode mode, engine::Rng& rng,
                                 float* action) const {
  ddpg.Act(obs, descriptor, goal, action);
  if (mode == engine::ActMode::kExploit) return;
  learners::AddExplorationNoise(config_.noise_eps, config_.random_eps, config_.ddpg.max_u, rng,
                                action, action_dim_);
}

}  // namespace im3hrl::algorithms::agents
