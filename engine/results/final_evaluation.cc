#include "engine/results/final_evaluation.h"

#include <cmath>

namespace im3hrl::engine {

std::vector<ModuleEvaluation> FinalEvaluation(const TrialResults& trial) {
  std::vector<ModuleEvaluation> out;
  const size_t rows = trial.eval_episode.size(), modules = trial.modules.size();
  if (rows == 0) return out;
  for (size_t m = 0; m < modules; ++m) {
    ModuleEvaluation e;
    e.module = trial.modules[m];
    e.success = trial.eval_success[(rows - 1) * modules + m];
    e.episodes = trial.eval_episodes[(rows - 1) * modules + m];
    e.seeds = std::isnan(e.success) ? 0 : 1;
    out.push_back(e);
  }
  return out;
}

std::vector<MethodEvaluation> FinalEvaluationAcrossSeeds(const RunResults& run) {
  std::vector<MethodEvaluation> methods;
  for (const TrialResults& trial : run.trials) {
    const std::vector<ModuleEvaluation> final_row = FinalEvaluation(trial);
    if (final_row.empty()) continue;
    MethodEvaluation* method = nullptr;
    for (MethodEvaluation& m : methods) {
      if (m.method == trial.method) method = &m;
    }
    if (method == nullptr) {
      methods.push_back({trial.method, {}});
      method = &methods.back();
      for (const ModuleEvaluation& e : final_row) method->modules.push_back({e.module, 0, 0, 0});
    }
    for (size_t m = 0; m < final_row.size() && m < method->modules.size(); ++m) {
      if (final_row[m].seeds == 0) continue;
      method->modules[m].success += final_row[m].success;  // a sum until the division below
      method->modules[m].episodes += final_row[m].episodes;
      ++method->modules[m].seeds;
    }
  }
  for (MethodEvaluation& method : methods) {
    for (ModuleEvaluation& e : method.modules) {
      e.success = e.seeds > 0 ? e.success / e.seeds : NAN;
    }
  }
  return methods;
}

}  // namespace im3hrl::engine
