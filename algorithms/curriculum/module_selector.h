// algorithms/curriculum/module_selector.h — competence, learning progress and module selection.
// Each module keeps a queue of recent self-evaluation outcomes (window l, reference 300):
// C = mean of the last w outcomes, LP = C(last w) − C(the w before), w = min(⌊n/2⌋, l) (paper
// eq. 7–8; CURIOUS logs CP = |LP|/2, the ½ cancels below). Selection probabilities:
//   "lp"  (CURIOUS, eq. 9):  p_i = ε/N + (1−ε)·|LP_i| / Σ_j |LP_j|
//   "clp" (IM3HRL, eq. 10):  p_i = ε/N + (1−ε)·(1−C_i)|LP_i| / Σ_j (1−C_j)|LP_j|
//   "random": p_i = 1/N.
// When the weights sum to zero, p is uniform (CURIOUS's fallback; the paper states none).
#pragma once

#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/rng.h"
#include "engine/core/state_archive.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::curriculum {

enum class Selection { kLp, kClp, kRandom };
inline constexpr engine::Choice<Selection> kSelectionNames[] = {
    {"lp", Selection::kLp}, {"clp", Selection::kClp}, {"random", Selection::kRandom}};

struct ModuleSelectorConfig {
  Selection selection = Selection::kLp;
  double epsilon = 0.4;
  int window = 300;

  template <typename V>
  void Visit(V& v) {
    v("selection", selection, kSelectionNames);
    v("epsilon", epsilon);
    v("window", window);
  }
  void Validate() const;
};

class CompetenceQueue {
 public:
  explicit CompetenceQueue(int window) : window_(window) {}
  void Push(bool success);
  double Competence() const;        // C
  double LearningProgress() const;  // signed LP
  int size() const { return static_cast<int>(outcomes_.size()); }
  const std::deque<char>& outcomes() const { return outcomes_; }
  void Restore(const std::deque<char>& outcomes);  // a checkpoint's; at most 2 × window

 private:
  int window_;
  std::deque<char> outcomes_;  // at most 2 × window, newest at the back
};

class ModuleSelector {
 public:
  ModuleSelector(const ModuleSelectorConfig& config, int num_modules);

  void Record(int module, bool success);
  void Update();  // recompute probabilities from the queues (once per rollout call)
  int Sample(engine::Rng& rng) const;

  const std::vector<double>& probabilities() const { return probabilities_; }
  std::vector<double> Competence() const;
  std::vector<double> LearningProgress() const;
  int num_modules() const { return static_cast<int>(queues_.size()); }

  // Queues and probabilities, bit-exact (a checkpoint); loading needs as many modules and the
  // same window (InputError otherwise).
  void Archive(engine::StateArchive& a);

 private:
  ModuleSelectorConfig config_;
  Selection selection_;
  std::vector<CompetenceQueue> queues_;
  std::vector<double> probabilities_;
};

// p_i = ε/N + (1−ε)·w_i/Σw (uniform if Σw = 0): the mixing rule shared by selection and replay.
std::vector<double> MixWithUniform(const std::vector<double>& weights, double epsilon);

// How replay splits a minibatch over modules (spec key `replay_modules`): by |LP| (CURIOUS), by
// (1 − C)|LP| (IM3HRL, eq. 10) or uniformly (M-UVFA). The weights go to MixWithUniform.
enum class ReplayModules { kLp, kClp, kUniform };
inline constexpr engine::Choice<ReplayModules> kReplayModulesNames[] = {
    {"lp", ReplayModules::kLp}, {"clp", ReplayModules::kClp}, {"uniform", ReplayModules::kUniform}};
std::vector<double> ReplayWeights(const ModuleSelector& selector, ReplayModules rule);

}  // namespace im3hrl::algorithms::curriculum
