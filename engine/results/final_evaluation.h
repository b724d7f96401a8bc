// engine/results/final_evaluation.h — the last evaluation row of each trial, and its mean across a
// method's seeds (what `im3hrl evaluate` prints). A module's mean is over the seeds where its
// success is a number (NaN: no evaluation episode of it in that row); its episodes are those
// seeds' episodes summed.
#pragma once

#include <string>
#include <vector>

#include "engine/results/result_reader.h"

namespace im3hrl::engine {

struct ModuleEvaluation {
  std::string module;
  double success = 0;  // NaN: no episode (a trial), or no seed with a number (a method)
  int episodes = 0;
  int seeds = 0;  // seeds that count toward `success` (a trial: 1, or 0 for NaN)
};

// Per module, the trial's last evaluation row; empty for a trial with no evaluation yet.
std::vector<ModuleEvaluation> FinalEvaluation(const TrialResults& trial);

struct MethodEvaluation {
  std::string method;
  std::vector<ModuleEvaluation> modules;
};

// Per method, in the order of its first trial that has an evaluation; methods whose trials have
// none are left out.
std::vector<MethodEvaluation> FinalEvaluationAcrossSeeds(const RunResults& run);

}  // namespace im3hrl::engine
