// algorithms/agents/learner_common.h — the parts every DDPG-based agent shares.
// LearnerConfig: behaviour noise, normaliser sampling and the DDPG learner (its keys sit in the
// method table, DDPG's under `ddpg.`). UpdateAverages: per-cycle means of the update statistics
// as the train/ series record them. CurriculumOf: a selector's state as the trial loop records it.
// The streams, noise and normaliser feed around the learner: DdpgAgentCore (ddpg_agent_core.h).
#pragma once

#include <string>
#include <vector>

#include "algorithms/curriculum/module_selector.h"
#include "algorithms/learners/ddpg.h"
#include "engine/core/agent.h"

namespace im3hrl::algorithms::agents {

struct LearnerConfig {
  double noise_eps = 0.2;        // Gaussian action noise std (× max_u)
  double random_eps = 0.3;       // probability of a uniformly random action
  int normalizer_samples = 100;  // HER-sampled transitions per worker and rollout call
  // The paper freezes the weights of unselected goal slots. With goal normalisation on, a zero
  // slot reaches the networks as −μ/σ, so its first-layer weights still learn; true sets the
  // normalised entries outside the pursued module's slot to 0 in every actor and critic input
  // (acting included), which makes their weight gradients exactly zero (docs/algorithms.md).
  bool mask_unselected_goals = false;
  learners::DdpgConfig ddpg;

  template <typename V>
  void Visit(V& v) {
    v("noise_eps", noise_eps);
    v("random_eps", random_eps);
    v("normalizer_samples", normalizer_samples);
    v("mask_unselected_goals", mask_unselected_goals);
    v("ddpg", ddpg);
  }
  void Validate() const;
};

class UpdateAverages {
 public:
  void Add(const learners::DdpgUpdateStats& stats);
  // critic_loss, actor_loss, q_mean, target_mean (NaN when no update ran).
  std::vector<float> Means() const;
  static std::vector<std::string> Names();

 private:
  double critic_ = 0, actor_ = 0, q_ = 0, target_ = 0;
  int count_ = 0;
};

engine::CurriculumState CurriculumOf(const curriculum::ModuleSelector& selector);

}  // namespace im3hrl::algorithms::agents
