#include "algorithms/agents/flat_her_agent.h"

#include <cmath>

#include "algorithms/learners/exploration.h"
#include "engine/check.h"

namespace im3hrl::algorithms::agents {
namespace {

curriculum::ModuleSelectorConfig UniformSelection(int window) {
  curriculum::ModuleSelectorConfig config;
  config.selection = "random";
  config.window = window;
  return config;
}

}  // namespace

using engine::Require;

void FlatHerConfig::Validate() const {
  Require(flat_reward == "all" || flat_reward == "concatenated", "flat_reward", flat_reward,
          "must be \"all\" or \"concatenated\"");
  Require(threshold_m > 0, "threshold_m", threshold_m, "must be > 0");
  Require(window >= 1, "window", window, "must be at least 1");
  replay.Validate();
  learner.Validate();
}

std::vector<std::string> FlatHerAgent::MetricNames() {
  std::vector<std::string> names = UpdateAverages::Names();
  names.push_back("replay_episodes");
  return names;
}

FlatHerAgent::FlatHerAgent(const FlatHerConfig& config, const engine::AgentContext& context)
    : config_(config),
      layout_(context.env.layout()),
      schedule_(context.schedule),
      seed_(context.seed),
      init_rng_(context.seed, "agent.init"),
      ddpg_(config.learner.ddpg,
            learners::DdpgDims{layout_.obs_dim, 0, layout_.goal_dim(), layout_.action_dim},
            init_rng_),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle(), config.flat_reward, config.threshold_m),
      selector_(UniformSelection(config.window), layout_.num_modules()) {}

int FlatHerAgent::SelectModule(engine::Rng& rng) {
  // The policy pursues every goal; the module only names which constraint the episode is
  // scored on.
  return static_cast<int>(rng.UniformInt(layout_.num_modules()));
}

void FlatHerAgent::Act(const float* obs, int /*module*/, const float* goal, engine::ActMode mode,
                       engine::Rng& rng, float* action) {
  ddpg_.Act(obs, nullptr, goal, action);
  if (mode == engine::ActMode::kExploit) return;
  learners::AddExplorationNoise(config_.learner.noise_eps, config_.learner.random_eps,
                                config_.learner.ddpg.max_u, rng, action, layout_.action_dim);
}

void FlatHerAgent::Store(const engine::Episode& episode) {
  engine::Rng rng(seed_, "agent.store", static_cast<uint64_t>(stored_++));
  replay_.Store(episode, rng);
}

void FlatHerAgent::EndRolloutCall() {
  selector_.Update();
  engine::Rng rng(seed_, "agent.normalizer", static_cast<uint64_t>(rollout_calls_++));
  if (SampleNewEpisodes(replay_, config_.learner.normalizer_samples * schedule_.workers, rng,
                        normalizer_batch_)) {
    ddpg_.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
  }
}

void FlatHerAgent::TrainCycle(std::vector<float>& metrics) {
  UpdateAverages averages;
  if (replay_.size() > 0) {
    for (int u = 0; u < schedule_.updates; ++u) {
      engine::Rng rng(seed_, "agent.replay", static_cast<uint64_t>(updates_++));
      replay_.Sample(schedule_.workers * schedule_.batch_size, rng, batch_);
      averages.Add(ddpg_.Update(batch_.data, schedule_.workers));
    }
    ddpg_.UpdateTargets();
  }
  metrics = averages.Means();
  metrics.push_back(static_cast<float>(replay_.size()));
}

engine::CurriculumState FlatHerAgent::Curriculum() const { return CurriculumOf(selector_); }

}  // namespace im3hrl::algorithms::agents
