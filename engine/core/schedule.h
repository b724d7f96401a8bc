// engine/core/schedule.h — the trial schedule, defaults at the paper's scale.
// Per epoch: `cycles` rollout calls of workers × envs_per_worker episodes, each followed by
// `updates` gradient steps; then `eval_episodes` noise-free evaluation episodes. "Workers" are a
// semantic parameter, not threads: 19 workers on one core give the numbers of 19 machines.
#pragma once

#include <cstdint>
#include <string>

#include "engine/core/visit.h"

namespace im3hrl::engine {

enum class EvalModules { kBalanced, kRandom };
enum class SelfEvaluationModules { kUniform, kSelector };
inline constexpr Choice<EvalModules> kEvalModulesNames[] = {{"balanced", EvalModules::kBalanced},
                                                            {"random", EvalModules::kRandom}};
inline constexpr Choice<SelfEvaluationModules> kSelfEvaluationModulesNames[] = {
    {"uniform", SelfEvaluationModules::kUniform}, {"selector", SelfEvaluationModules::kSelector}};

// Bounds on the products of schedule keys: each factor may be a valid int while the product
// overflows one (or the memory); the paper needs 38 episodes per cycle and 4 864-row batches.
inline constexpr int64_t kMaxEpisodesPerCycle = 10000;             // workers × envs_per_worker
inline constexpr int64_t kMaxMinibatchRows = int64_t{1} << 20;     // workers × batch_size
inline constexpr int64_t kMaxTrainingEpisodes = int64_t{1} << 40;  // epochs × cycles × above
// Episodes per cycle × the env's episode_steps (checked by PreflightSpec, which knows the env).
inline constexpr int64_t kMaxTransitionsPerCycle = int64_t{1} << 22;

struct ScheduleConfig {
  int epochs = 316;
  int cycles = 25;
  int workers = 19;
  int envs_per_worker = 2;
  int updates = 100;
  int batch_size = 256;  // per worker; worker gradients are summed
  int eval_episodes = 190;
  // "balanced": evaluation episode i pursues module i mod N; "random": uniform draws (reference).
  EvalModules eval_modules = EvalModules::kBalanced;
  bool evaluate_before_training = true;  // the reference logs an evaluation as epoch -1
  double p_eval = 0.1;  // per worker and rollout call: a noise-free self-evaluation rollout
  // "uniform": self-evaluation modules drawn uniformly (the papers' intent); "selector": drawn
  // from the agent's selection probabilities (what the CURIOUS code does when rank 0 explores).
  SelfEvaluationModules self_evaluation_modules = SelfEvaluationModules::kUniform;
  bool store_self_evaluation = true;  // CURIOUS stores self-evaluation episodes in replay too

  int episodes_per_cycle() const { return workers * envs_per_worker; }

  template <typename V>
  void Visit(V& v) {
    v("epochs", epochs);
    v("cycles", cycles);
    v("workers", workers);
    v("envs_per_worker", envs_per_worker);
    v("updates", updates);
    v("batch_size", batch_size);
    v("eval_episodes", eval_episodes);
    v("eval_modules", eval_modules, kEvalModulesNames);
    v("evaluate_before_training", evaluate_before_training);
    v("p_eval", p_eval);
    v("self_evaluation_modules", self_evaluation_modules, kSelfEvaluationModulesNames);
    v("store_self_evaluation", store_self_evaluation);
  }
  void Validate() const;
};

}  // namespace im3hrl::engine
