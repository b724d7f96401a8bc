#include "algorithms/curriculum/module_selector.h"

#include <cmath>
#include <string>

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::algorithms::curriculum {

using engine::Require;

void ModuleSelectorConfig::Validate() const {
  Require(epsilon >= 0.0 && epsilon <= 1.0, "epsilon", epsilon, "must be in [0, 1]");
  Require(window >= 1, "window", window, "must be at least 1");
}

void CompetenceQueue::Push(bool success) {
  outcomes_.push_back(success ? 1 : 0);
  if (static_cast<int>(outcomes_.size()) > 2 * window_) outcomes_.pop_front();
}

double CompetenceQueue::Competence() const {
  const int n = size();
  if (n <= 2) return 0.0;
  const int w = std::min(n / 2, window_);
  int recent = 0;
  for (int i = n - w; i < n; ++i) recent += outcomes_[i];
  return static_cast<double>(recent) / w;
}

double CompetenceQueue::LearningProgress() const {
  const int n = size();
  if (n <= 2) return 0.0;
  const int w = std::min(n / 2, window_);
  int recent = 0, earlier = 0;
  for (int i = n - w; i < n; ++i) recent += outcomes_[i];
  for (int i = n - 2 * w; i < n - w; ++i) earlier += outcomes_[i];
  return static_cast<double>(recent - earlier) / w;
}

std::vector<double> MixWithUniform(const std::vector<double>& weights, double epsilon) {
  const int n = static_cast<int>(weights.size());
  double total = 0.0;
  for (double w : weights) total += w;
  std::vector<double> p(n, 1.0 / n);
  if (total <= 0.0) return p;
  for (int i = 0; i < n; ++i) p[i] = epsilon / n + (1.0 - epsilon) * weights[i] / total;
  return p;
}

ModuleSelector::ModuleSelector(const ModuleSelectorConfig& config, int num_modules)
    : config_(config),
      selection_(config.selection),
      queues_(num_modules, CompetenceQueue(config.window)),
      probabilities_(num_modules, 1.0 / num_modules) {
  IM3HRL_DEMAND(num_modules >= 1, "a selector needs modules");
}

void ModuleSelector::Record(int module, bool success) { queues_.at(module).Push(success); }

void ModuleSelector::Update() {
  const int n = num_modules();
  if (selection_ == Selection::kRandom) {
    probabilities_.assign(n, 1.0 / n);
    return;
  }
  std::vector<double> weights(n);
  for (int i = 0; i < n; ++i) {
    const double lp = std::abs(queues_[i].LearningProgress());
    weights[i] = selection_ == Selection::kClp ? (1.0 - queues_[i].Competence()) * lp : lp;
  }
  probabilities_ = MixWithUniform(weights, config_.epsilon);
}

int ModuleSelector::Sample(engine::Rng& rng) const {
  const double u = rng.Uniform();
  double cumulative = 0.0;
  for (int i = 0; i + 1 < num_modules(); ++i) {
    cumulative += probabilities_[i];
    if (u < cumulative) return i;
  }
  return num_modules() - 1;
}

std::vector<double> ModuleSelector::Competence() const {
  std::vector<double> c;
  for (const CompetenceQueue& q : queues_) c.push_back(q.Competence());
  return c;
}

std::vector<double> ModuleSelector::LearningProgress() const {
  std::vector<double> lp;
  for (const CompetenceQueue& q : queues_) lp.push_back(q.LearningProgress());
  return lp;
}

std::vector<double> ReplayWeights(const ModuleSelector& selector, ReplayModules rule) {
  const int n = selector.num_modules();
  if (rule == ReplayModules::kUniform) return std::vector<double>(n, 0.0);
  const std::vector<double> lp = selector.LearningProgress();
  const std::vector<double> c = selector.Competence();
  std::vector<double> weights(n);
  for (int m = 0; m < n; ++m) {
    weights[m] = std::abs(lp[m]) * (rule == ReplayModules::kClp ? 1.0 - c[m] : 1.0);
  }
  return weights;
}

void CompetenceQueue::Restore(const std::deque<char>& outcomes) {
  if (static_cast<int>(outcomes.size()) > 2 * window_) {
    throw engine::InputError("saved competence queue holds " + std::to_string(outcomes.size()) +
                             " outcomes, more than twice the window " + std::to_string(window_));
  }
  outcomes_ = outcomes;
}

void ModuleSelector::Archive(engine::StateArchive& a) {
  a.Expect("window", int64_t{config_.window}, "saved module selector has another window");
  std::vector<double> p = probabilities_;
  a.List("probabilities", p);
  if (p.size() != queues_.size()) {
    throw engine::InputError("saved module selector has " + std::to_string(p.size()) +
                             " modules, this one " + std::to_string(queues_.size()));
  }
  for (size_t m = 0; m < queues_.size(); ++m) {
    const std::deque<char>& q = queues_[m].outcomes();
    std::vector<int> outcomes(q.begin(), q.end());
    a.List("queue_" + std::to_string(m), outcomes);
    if (!a.loading()) continue;
    std::deque<char> restored;
    for (int v : outcomes) {
      if (v != 0 && v != 1) throw engine::InputError("saved outcome is neither 0 nor 1");
      restored.push_back(v != 0 ? 1 : 0);
    }
    queues_[m].Restore(restored);
  }
  probabilities_ = p;
}

}  // namespace im3hrl::algorithms::curriculum
