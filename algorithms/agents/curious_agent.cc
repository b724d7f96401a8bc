#include "algorithms/agents/curious_agent.h"

#include <algorithm>
#include <cmath>

#include "engine/core/choice.h"

namespace im3hrl::algorithms::agents {

void CuriousConfig::Validate() const {
  selector.Validate();
  replay.Validate();
  learner.Validate();
}

std::vector<std::string> CuriousAgent::MetricNames() {
  std::vector<std::string> names = UpdateAverages::Names();
  names.push_back("replay_episodes");
  return names;
}

CuriousAgent::CuriousAgent(const CuriousConfig& config, const engine::AgentContext& context)
    : config_(config),
      layout_(context.env.layout()),
      replay_modules_(config.replay_modules),
      core_(config.learner, context),
      ddpg_(core_.NewLearner(learners::DdpgDims{layout_.obs_dim, layout_.num_modules(),
                                                layout_.goal_dim(), layout_.action_dim})),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle()),
      selector_(config.selector, layout_.num_modules()) {}

void CuriousAgent::Act(int lane, const float* obs, int module, const float* goal,
                       engine::ActMode mode, engine::Rng& rng, float* action) {
  core_.ActWithNoise(ddpg_, lane, obs, core_.Descriptor(module), goal, mode, rng, action);
}

void CuriousAgent::Store(const engine::Episode& episode) {
  engine::Rng rng = core_.NextStoreStream();
  replay_.Store(episode, rng);
}

void CuriousAgent::EndRolloutCall() {
  selector_.Update();
  core_.FeedNormalizer(replay_, ddpg_);
}

void CuriousAgent::TrainCycle(std::vector<float>& metrics) {
  const engine::ScheduleConfig& schedule = core_.schedule();
  UpdateAverages averages;
  const std::vector<double> proportions = replay_.Proportions(
      curriculum::ReplayWeights(selector_, replay_modules_), config_.selector.epsilon);
  const bool has_data =
      std::any_of(proportions.begin(), proportions.end(), [](double p) { return p > 0; });
  if (has_data) {
    for (int u = 0; u < schedule.updates; ++u) {
      engine::Rng rng = core_.NextReplayStream();
      replay_.Sample(proportions, core_.replay_batch(), rng, batch_);
      averages.Add(ddpg_.Update(batch_.data, schedule.workers));
    }
    ddpg_.UpdateTargets();  // once per cycle, as the reference
  }
  metrics = averages.Means();
  metrics.push_back(static_cast<float>(replay_.store().live_episodes()));
}

engine::CurriculumState CuriousAgent::Curriculum() const { return CurriculumOf(selector_); }

void CuriousAgent::ArchiveState(engine::StateArchive& a) {
  core_.ArchiveCounters(a);
  a.Child("ddpg", ddpg_);
  a.Child("replay", replay_);
  a.Child("selector", selector_);
}

}  // namespace im3hrl::algorithms::agents
