#include "algorithms/agents/random_agent.h"

#include "algorithms/agents/learner_common.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::agents {

RandomAgent::RandomAgent(const RandomAgentConfig& config, const engine::EnvLayout& layout)
    : action_dim_(layout.action_dim), selector_(config.selector, layout.num_modules()) {}

void RandomAgent::Act(int /*lane*/, const float* /*obs*/, int /*module*/, const float* /*goal*/,
                      engine::ActMode /*mode*/, engine::Rng& rng, float* action) {
  for (int i = 0; i < action_dim_; ++i) action[i] = static_cast<float>(rng.Uniform(-1.0, 1.0));
}

void RandomAgent::Store(const engine::Episode& /*episode*/) { ++stored_episodes_; }

void RandomAgent::TrainCycle(std::vector<float>& metrics) {
  metrics.assign(1, static_cast<float>(stored_episodes_));
}

engine::CurriculumState RandomAgent::Curriculum() const { return CurriculumOf(selector_); }

void RandomAgent::ArchiveState(engine::StateArchive& a) {
  a.Value("stored_episodes", stored_episodes_);
  a.Child("selector", selector_);
}

}  // namespace im3hrl::algorithms::agents
