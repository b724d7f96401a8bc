#include "algorithms/agents/mg_me_agent.h"

#include <memory>

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::algorithms::agents {

using engine::Require;

void MgMeConfig::Validate() const {
  selector.Validate();
  Require(expert_selection != ExpertSelection::kLp ||
              selector.selection != curriculum::Selection::kRandom,
          "expert_selection", ChoiceName(expert_selection, kExpertSelectionNames),
          "\"lp\" needs selection = \"lp\" or \"clp\" (with \"random\" it would draw experts "
          "uniformly, the released code's bug)");
  replay.Validate();
  learner.Validate();
}

std::vector<std::string> MgMeAgent::MetricNames() {
  std::vector<std::string> names = UpdateAverages::Names();
  names.push_back("expert");
  names.push_back("replay_episodes");
  return names;
}

MgMeAgent::MgMeAgent(const MgMeConfig& config, const engine::AgentContext& context)
    : config_(config),
      layout_(context.env.layout()),
      expert_selection_(config.expert_selection),
      core_(config.learner, context),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle()),
      selector_(config.selector, layout_.num_modules()) {
  const learners::DdpgDims dims{layout_.obs_dim, layout_.num_modules(), layout_.goal_dim(),
                                layout_.action_dim};
  for (int m = 0; m < layout_.num_modules(); ++m) {
    experts_.push_back(std::make_unique<learners::Ddpg>(core_.NewLearner(dims, m)));
  }
  if (expert_selection_ == ExpertSelection::kLp) ChooseNextExpert();  // from uniform p at the start
}

void MgMeAgent::Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
                    engine::Rng& rng, float* action) {
  core_.ActWithNoise(*experts_[module], lane, obs, core_.Descriptor(module), goal, mode, rng,
                     action);
}

void MgMeAgent::Store(const engine::Episode& episode) {
  engine::Rng rng = core_.NextStoreStream();
  replay_.Store(episode, rng);
}

void MgMeAgent::EndRolloutCall() {
  selector_.Update();
  // Only the expert in training, as in the reference (only its store_episode runs): the others
  // keep the statistics their weights were trained with, so their evaluations stay valid.
  core_.FeedNormalizer(replay_, *experts_[expert_]);
}

void MgMeAgent::ChooseNextExpert() {
  const int n = layout_.num_modules();
  if (expert_selection_ == ExpertSelection::kCycle) {
    expert_ = static_cast<int>(epochs_ % n);
  } else {
    engine::Rng rng = core_.ExpertStream(epochs_);
    expert_ = selector_.Sample(rng);
  }
}

void MgMeAgent::TrainCycle(std::vector<float>& metrics) {
  const engine::ScheduleConfig& schedule = core_.schedule();
  UpdateAverages averages;
  std::vector<double> proportions(layout_.num_modules(), 0.0);
  proportions[expert_] = 1.0;  // each expert replays its own module's buffer only
  learners::Ddpg& ddpg = *experts_[expert_];
  if (replay_.buffer_size(replay_.buffer_of(expert_)) > 0) {
    for (int u = 0; u < schedule.updates; ++u) {
      engine::Rng rng = core_.NextReplayStream();
      replay_.Sample(proportions, core_.replay_batch(), rng, batch_);
      averages.Add(ddpg.Update(batch_.data, schedule.workers));
    }
    ddpg.UpdateTargets();
  }
  metrics = averages.Means();
  metrics.push_back(static_cast<float>(expert_));
  metrics.push_back(static_cast<float>(replay_.store().live_episodes()));
  if (++cycles_ % schedule.cycles == 0) {
    ++epochs_;
    ChooseNextExpert();
  }
}

engine::CurriculumState MgMeAgent::Curriculum() const {
  engine::CurriculumState state = CurriculumOf(selector_);
  // The module the rollouts pursue: one-hot on the current expert.
  for (int m = 0; m < layout_.num_modules(); ++m) state.probability[m] = m == expert_ ? 1.0f : 0.0f;
  return state;
}

void MgMeAgent::ArchiveState(engine::StateArchive& a) {
  a.Expect("experts", static_cast<int64_t>(experts_.size()),
           "saved MG-ME agent has another number of experts");
  core_.ArchiveCounters(a);
  int64_t expert = expert_;
  a.Value("expert", expert);
  if (expert < 0 || expert >= static_cast<int64_t>(experts_.size())) {
    throw engine::InputError("saved MG-ME expert " + std::to_string(expert) + " does not exist");
  }
  expert_ = static_cast<int>(expert);
  a.Value("mg_me_cycles", cycles_);
  a.Value("mg_me_epochs", epochs_);
  for (size_t e = 0; e < experts_.size(); ++e) a.Child("expert_" + std::to_string(e), *experts_[e]);
  a.Child("replay", replay_);
  a.Child("selector", selector_);
}

}  // namespace im3hrl::algorithms::agents
