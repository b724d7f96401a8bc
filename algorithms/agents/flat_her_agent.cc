#include "algorithms/agents/flat_her_agent.h"

#include <cmath>

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::algorithms::agents {
namespace {

curriculum::ModuleSelectorConfig UniformSelection(int window) {
  curriculum::ModuleSelectorConfig config;
  config.selection = curriculum::Selection::kRandom;
  config.window = window;
  return config;
}

}  // namespace

using engine::Require;

void FlatHerConfig::Validate() const {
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
      core_(config.learner, context),
      ddpg_(core_.NewLearner(
          learners::DdpgDims{layout_.obs_dim, 0, layout_.goal_dim(), layout_.action_dim})),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle(), config.flat_reward, config.threshold_m),
      selector_(UniformSelection(config.window), layout_.num_modules()) {}

int FlatHerAgent::SelectModule(engine::Rng& rng) {
  // The policy pursues every goal; the module only names which constraint the episode is
  // scored on.
  return static_cast<int>(rng.UniformInt(layout_.num_modules()));
}

void FlatHerAgent::Act(int lane, const float* obs, int /*module*/, const float* goal,
                       engine::ActMode mode, engine::Rng& rng, float* action) {
  core_.ActWithNoise(ddpg_, lane, obs, /*descriptor=*/nullptr, goal, mode, rng, action);
}

void FlatHerAgent::Store(const engine::Episode& episode) {
  engine::Rng rng = core_.NextStoreStream();
  replay_.Store(episode, rng);
}

void FlatHerAgent::EndRolloutCall() {
  selector_.Update();
  core_.FeedNormalizer(replay_, ddpg_);
}

void FlatHerAgent::TrainCycle(std::vector<float>& metrics) {
  const engine::ScheduleConfig& schedule = core_.schedule();
  UpdateAverages averages;
  if (replay_.size() > 0) {
    for (int u = 0; u < schedule.updates; ++u) {
      engine::Rng rng = core_.NextReplayStream();
      replay_.Sample(core_.replay_batch(), rng, batch_);
      averages.Add(ddpg_.Update(batch_.data, schedule.workers));
    }
    ddpg_.UpdateTargets();
  }
  metrics = averages.Means();
  metrics.push_back(static_cast<float>(replay_.size()));
}

engine::CurriculumState FlatHerAgent::Curriculum() const { return CurriculumOf(selector_); }

void FlatHerAgent::ArchiveState(engine::StateArchive& a) {
  core_.ArchiveCounters(a);
  a.Child("ddpg", ddpg_);
  a.Child("replay", replay_);
  a.Child("selector", selector_);
}

}  // namespace im3hrl::algorithms::agents
