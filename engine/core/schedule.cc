#include "engine/core/schedule.h"

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::engine {

void ScheduleConfig::Validate() const {
  Require(epochs >= 0, "epochs", epochs, "must be at least 0");
  Require(cycles >= 1, "cycles", cycles, "must be at least 1");
  Require(workers >= 1, "workers", workers, "must be at least 1");
  Require(envs_per_worker >= 1, "envs_per_worker", envs_per_worker, "must be at least 1");
  Require(updates >= 0, "updates", updates, "must be at least 0");
  Require(batch_size >= 1, "batch_size", batch_size, "must be at least 1");
  Require(eval_episodes >= 0, "eval_episodes", eval_episodes, "must be at least 0");
  // Products in 64 bits: each factor is an int, so none of them can overflow here.
  const int64_t per_cycle = int64_t{workers} * envs_per_worker;
  Require(per_cycle <= kMaxEpisodesPerCycle, "envs_per_worker", envs_per_worker,
          "workers x envs_per_worker = " + std::to_string(per_cycle) +
              " episodes per cycle; at most " + std::to_string(kMaxEpisodesPerCycle));
  const int64_t minibatch = int64_t{workers} * batch_size;
  Require(minibatch <= kMaxMinibatchRows, "batch_size", batch_size,
          "workers x batch_size = " + std::to_string(minibatch) + " rows per update; at most " +
              std::to_string(kMaxMinibatchRows));
  // epochs x cycles < 2^62 and per_cycle <= 10^4: the test cannot overflow either.
  const int64_t cycles_total = int64_t{epochs} * cycles;
  Require(cycles_total <= kMaxTrainingEpisodes / per_cycle, "epochs", epochs,
          "epochs x cycles x episodes per cycle exceeds " + std::to_string(kMaxTrainingEpisodes) +
              " training episodes");
  Require(p_eval >= 0.0 && p_eval <= 1.0, "p_eval", p_eval, "must be in [0, 1]");
}

}  // namespace im3hrl::engine
