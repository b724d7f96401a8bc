#include "algorithms/agents/curious_agent.h"

#include <algorithm>
#include <cmath>

#include "algorithms/learners/exploration.h"
#include "engine/check.h"

namespace im3hrl::algorithms::agents {

using engine::Require;

void CuriousConfig::Validate() const {
  selector.Validate();
  replay.Validate();
  learner.Validate();
  Require(replay_modules == "lp" || replay_modules == "clp" || replay_modules == "uniform",
          "replay_modules", replay_modules, "must be \"lp\", \"clp\" or \"uniform\"");
}

std::vector<std::string> CuriousAgent::MetricNames() {
  std::vector<std::string> names = UpdateAverages::Names();
  names.push_back("replay_episodes");
  return names;
}

CuriousAgent::CuriousAgent(const CuriousConfig& config, const engine::AgentContext& context)
    : config_(config),
      layout_(context.env.layout()),
      schedule_(context.schedule),
      seed_(context.seed),
      init_rng_(context.seed, "agent.init"),
      ddpg_(config.learner.ddpg,
            learners::DdpgDims{layout_.obs_dim, layout_.num_modules(), layout_.goal_dim(),
                               layout_.action_dim},
            init_rng_),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle()),
      selector_(config.selector, layout_.num_modules()),
      descriptor_(layout_.num_modules(), 0.0f) {}

void CuriousAgent::Act(const float* obs, int module, const float* goal, engine::ActMode mode,
                       engine::Rng& rng, float* action) {
  std::fill(descriptor_.begin(), descriptor_.end(), 0.0f);
  descriptor_[module] = 1.0f;
  ddpg_.Act(obs, descriptor_.data(), goal, action);
  if (mode == engine::ActMode::kExploit) return;
  learners::AddExplorationNoise(config_.learner.noise_eps, config_.learner.random_eps,
                                config_.learner.ddpg.max_u, rng, action, layout_.action_dim);
}

void CuriousAgent::Store(const engine::Episode& episode) {
  engine::Rng rng(seed_, "agent.store", static_cast<uint64_t>(stored_++));
  replay_.Store(episode, rng);
}

void CuriousAgent::EndRolloutCall() {
  selector_.Update();
  engine::Rng rng(seed_, "agent.normalizer", static_cast<uint64_t>(rollout_calls_++));
  if (SampleNewEpisodes(replay_, config_.learner.normalizer_samples * schedule_.workers, rng,
                        normalizer_batch_)) {
    ddpg_.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
  }
}

std::vector<double> CuriousAgent::ReplayWeights() const {
  const int n = layout_.num_modules();
  if (config_.replay_modules == "uniform") return std::vector<double>(n, 0.0);
  const std::vector<double> lp = selector_.LearningProgress();
  const std::vector<double> c = selector_.Competence();
  std::vector<double> weights(n);
  for (int m = 0; m < n; ++m) {
    weights[m] = std::abs(lp[m]) * (config_.replay_modules == "clp" ? 1.0 - c[m] : 1.0);
  }
  return weights;
}

void CuriousAgent::TrainCycle(std::vector<float>& metrics) {
  UpdateAverages averages;
  const std::vector<double> proportions =
      replay_.Proportions(ReplayWeights(), config_.selector.epsilon);
  const bool has_data =
      std::any_of(proportions.begin(), proportions.end(), [](double p) { return p > 0; });
  if (has_data) {
    for (int u = 0; u < schedule_.updates; ++u) {
      engine::Rng rng(seed_, "agent.replay", static_cast<uint64_t>(updates_++));
      replay_.Sample(proportions, schedule_.workers * schedule_.batch_size, rng, batch_);
      averages.Add(ddpg_.Update(batch_.data, schedule_.workers));
    }
    ddpg_.UpdateTargets();  // once per cycle, as the reference
  }
  metrics = averages.Means();
  metrics.push_back(static_cast<float>(replay_.store().live_episodes()));
}

engine::CurriculumState CuriousAgent::Curriculum() const { return CurriculumOf(selector_); }

}  // namespace im3hrl::algorithms::agents
