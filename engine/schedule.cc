#include "engine/schedule.h"

#include "engine/check.h"
#include "engine/choice.h"

namespace im3hrl::engine {

EvalModules ScheduleConfig::ResolveEvalModules() const {
  static constexpr Choice<EvalModules> kNames[] = {{"balanced", EvalModules::kBalanced},
                                                   {"random", EvalModules::kRandom}};
  return ResolveChoice("eval_modules", eval_modules, kNames);
}

SelfEvaluationModules ScheduleConfig::ResolveSelfEvaluationModules() const {
  static constexpr Choice<SelfEvaluationModules> kNames[] = {
      {"uniform", SelfEvaluationModules::kUniform}, {"selector", SelfEvaluationModules::kSelector}};
  return ResolveChoice("self_evaluation_modules", self_evaluation_modules, kNames);
}

void ScheduleConfig::Validate() const {
  Require(epochs >= 0, "epochs", epochs, "must be at least 0");
  Require(cycles >= 1, "cycles", cycles, "must be at least 1");
  Require(workers >= 1, "workers", workers, "must be at least 1");
  Require(envs_per_worker >= 1, "envs_per_worker", envs_per_worker, "must be at least 1");
  Require(updates >= 0, "updates", updates, "must be at least 0");
  Require(batch_size >= 1, "batch_size", batch_size, "must be at least 1");
  Require(eval_episodes >= 0, "eval_episodes", eval_episodes, "must be at least 0");
  ResolveEvalModules();
  Require(p_eval >= 0.0 && p_eval <= 1.0, "p_eval", p_eval, "must be in [0, 1]");
  ResolveSelfEvaluationModules();
}

}  // namespace im3hrl::engine
