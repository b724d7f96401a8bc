#include "algorithms/flat_her_agent.h"

#include <cmath>
#include <limits>

#include "algorithms/exploration.h"
#include "engine/check.h"

namespace im3hrl::algorithms {
namespace {

ModuleSelectorConfig UniformSelection(int window) {
  ModuleSelectorConfig config;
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
  ddpg.Validate();
  Require(noise_eps >= 0, "noise_eps", noise_eps, "must be >= 0");
  Require(random_eps >= 0 && random_eps <= 1, "random_eps", random_eps, "must be in [0, 1]");
  Require(normalizer_samples >= 0, "normalizer_samples", normalizer_samples, "must be >= 0");
}

std::vector<std::string> FlatHerAgent::MetricNames() {
  return {"critic_loss", "actor_loss", "q_mean", "target_mean", "replay_episodes"};
}

FlatHerAgent::FlatHerAgent(const FlatHerConfig& config, const engine::AgentContext& context)
    : config_(config),
      layout_(context.env.layout()),
      schedule_(context.schedule),
      seed_(context.seed),
      init_rng_(context.seed, "agent.init"),
      ddpg_(config.ddpg, DdpgDims{layout_.obs_dim, 0, layout_.goal_dim(), layout_.action_dim},
            init_rng_),
      replay_(context.env, config.replay, config.flat_reward, config.threshold_m),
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
  AddExplorationNoise(config_.noise_eps, config_.random_eps, config_.ddpg.max_u, rng, action,
                      layout_.action_dim);
}

void FlatHerAgent::Store(const engine::Episode& episode) {
  engine::Rng rng(seed_, "agent.store", static_cast<uint64_t>(stored_++));
  replay_.Store(episode, rng);
}

void FlatHerAgent::EndRolloutCall() {
  selector_.Update();
  const int n = config_.normalizer_samples * schedule_.workers;
  if (replay_.has_new() && n > 0) {
    engine::Rng rng(seed_, "agent.normalizer", static_cast<uint64_t>(rollout_calls_));
    replay_.SampleNew(n, rng, normalizer_batch_);
    ddpg_.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
  }
  replay_.ClearNew();
  ++rollout_calls_;
}

void FlatHerAgent::TrainCycle(std::vector<float>& metrics) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double critic = 0, actor = 0, q = 0, target = 0;
  int steps = 0;
  if (replay_.size() > 0) {
    for (int u = 0; u < schedule_.updates; ++u) {
      engine::Rng rng(seed_, "agent.replay", static_cast<uint64_t>(updates_++));
      replay_.Sample(schedule_.workers * schedule_.batch_size, rng, batch_);
      const DdpgUpdateStats stats = ddpg_.Update(batch_.data, schedule_.workers);
      critic += stats.critic_loss;
      actor += stats.actor_loss;
      q += stats.q_mean;
      target += stats.target_mean;
      ++steps;
    }
    ddpg_.UpdateTargets();
  }
  auto mean = [&](double sum) { return static_cast<float>(steps ? sum / steps : nan); };
  metrics = {mean(critic), mean(actor), mean(q), mean(target), static_cast<float>(replay_.size())};
}

engine::CurriculumState FlatHerAgent::Curriculum() const {
  engine::CurriculumState state;
  for (double c : selector_.Competence()) state.competence.push_back(static_cast<float>(c));
  for (double lp : selector_.LearningProgress()) {
    state.learning_progress.push_back(static_cast<float>(lp));
  }
  for (double p : selector_.probabilities()) state.probability.push_back(static_cast<float>(p));
  return state;
}

}  // namespace im3hrl::algorithms
