// engine/run/trial_runner.h — the trial loop for one (method, seed).
// Per epoch: `cycles` rollout calls; in each, every worker runs envs_per_worker episodes (a
// noise-free self-evaluation with probability p_eval, decided per worker and call as the
// reference does), the agent stores them, refreshes its curriculum and trains one cycle. After
// each epoch, eval_episodes noise-free evaluation episodes measure success per module.
// Every random draw comes from a stream named by its role and indexed by episode, so a trial's
// numbers depend only on its seed and spec — never on threads or on other trials.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/schedule.h"
#include "engine/core/team.h"
#include "engine/core/trial_events.h"

namespace im3hrl::engine {

// Where a trial stands between two epochs: all a checkpoint needs besides the agent's state
// (every stream of the loop is indexed by these counters).
struct TrialProgress {
  int next_epoch = 0;
  int64_t training_episode = 0;
  int64_t env_steps = 0;
  int64_t eval_counter = 0;
  int64_t rollout_call = 0;
};

// Where a trial's episodes run besides `env` on this thread. `more_envs` (envs of the same spec,
// each its own object) let the episodes of a rollout call and of an evaluation run on
// 1 + more_envs.size() threads at once, as far as the agent supports lanes
// (Agent::PrepareLanes) and the build has OpenMP. With a `team` of several processes each rank
// runs its block of the workers' episodes (and of the evaluation's), and every rank receives all
// of them (Team::AllGather); an error or a stop on any rank stops every rank. Either way the
// agent gets the episodes in slot order, and an env keeps no state across a reset, so the
// numbers do not change.
struct TrialParallelism {
  std::vector<ModularGoalEnv*> more_envs;
  Team* team = nullptr;
};

// Called by RunTrial after an epoch's evaluation was handed to the observer, every
// every_epochs() epochs (the last epoch excluded: the trial is done then).
class TrialCheckpointer {
 public:
  virtual ~TrialCheckpointer() = default;
  virtual int every_epochs() const = 0;
  virtual void Save(const TrialProgress& progress, Agent& agent) = 0;
};

// Runs one rollout (no storage); `episode` receives the trajectory. Exposed for tests/tools.
// Throws std::runtime_error for a non-finite action from the agent.
// `kind` tells the agent which kind of episode this is (Agent::ChooseGoal); `lane` is the
// agent's acting lane (Agent::PrepareLanes) the calling thread owns.
void RunEpisode(ModularGoalEnv& env, Agent& agent, int module, ActMode mode, uint64_t seed,
                const char* stream_prefix, int64_t stream_index, int64_t training_episode,
                Episode& episode, EpisodeKind kind = EpisodeKind::kTraining, int lane = 0);

// Runs the whole trial; throws whatever env or agent throw, and std::runtime_error for agent
// output the loop cannot use (a non-finite action, a module out of range).
// With `resume`, the trial continues from that progress (the agent already loaded from the same
// checkpoint), skipping what came before; the rest is bit-identical to an uninterrupted trial.
// `parallel` spreads the trial over threads and processes; the numbers are those of one thread
// in one process (TrialParallelism).
void RunTrial(ModularGoalEnv& env, Agent& agent, const ScheduleConfig& schedule, uint64_t seed,
              TrialObserver& observer, TrialCheckpointer* checkpointer = nullptr,
              const TrialProgress* resume = nullptr, const TrialParallelism& parallel = {});

// Total training episodes of a trial (for progress and ETA).
int64_t TotalTrainingEpisodes(const ScheduleConfig& schedule);

}  // namespace im3hrl::engine
