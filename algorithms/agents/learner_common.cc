#include "algorithms/agents/learner_common.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/core/check.h"

namespace im3hrl::algorithms::agents {

using engine::Require;

void LearnerConfig::Validate() const {
  Require(noise_eps >= 0, "noise_eps", noise_eps, "must be >= 0");
  Require(random_eps >= 0 && random_eps <= 1, "random_eps", random_eps, "must be in [0, 1]");
  Require(normalizer_samples >= 0, "normalizer_samples", normalizer_samples, "must be >= 0");
  ddpg.Validate();
}

void UpdateAverages::Add(const learners::DdpgUpdateStats& stats) {
  // A diverged learner is a failed trial, not a curve of garbage: stop it with the numbers.
  if (!std::isfinite(stats.critic_loss) || !std::isfinite(stats.actor_loss)) {
    throw std::runtime_error("DDPG diverged: critic loss " + std::to_string(stats.critic_loss) +
                             ", actor loss " + std::to_string(stats.actor_loss) + " after " +
                             std::to_string(count_) + " updates of this cycle");
  }
  critic_ += stats.critic_loss;
  actor_ += stats.actor_loss;
  q_ += stats.q_mean;
  target_ += stats.target_mean;
  ++count_;
}

std::vector<float> UpdateAverages::Means() const {
  auto mean = [&](double sum) {
    return count_ ? static_cast<float>(sum / count_) : std::numeric_limits<float>::quiet_NaN();
  };
  return {mean(critic_), mean(actor_), mean(q_), mean(target_)};
}

std::vector<std::string> UpdateAverages::Names() {
  return {"critic_loss", "actor_loss", "q_mean", "target_mean"};
}

engine::CurriculumState CurriculumOf(const curriculum::ModuleSelector& selector) {
  engine::CurriculumState state;
  for (double c : selector.Competence()) state.competence.push_back(static_cast<float>(c));
  for (double lp : selector.LearningProgress()) {
    state.learning_progress.push_back(static_cast<float>(lp));
  }
  for (double p : selector.probabilities()) state.probability.push_back(static_cast<float>(p));
  return state;
}

}  // namespace im3hrl::algorithms::agents
