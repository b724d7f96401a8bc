// engine/core/agent.h — the learning-agent interface the trial loop drives, and what a factory
// gets. Per rollout call the loop asks the agent for modules, runs episodes with Act, reports
// self-evaluation outcomes, stores the episodes, then calls EndRolloutCall and TrainCycle.
// Agents own everything they learn; each trial owns its agent, so nothing is shared. Agent
// headers need only this (no spec library): experiments/ binds the spec names to factories.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/episode.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/schedule.h"
#include "engine/core/state_archive.h"

namespace im3hrl::engine {

class Rng;
class Team;

enum class ActMode { kExplore, kExploit };

// Which kind of episode is being run: a training rollout (stored, exploration noise), a
// self-evaluation (noise-free, its outcome feeds the competence queues) or a test evaluation
// (the per-epoch success measurement). Self-evaluation and test episodes are noise-free.
enum class EpisodeKind { kTraining, kSelfEvaluation, kTestEvaluation };

// Per-module curriculum state after a rollout call (the result file's curriculum/*).
struct CurriculumState {
  std::vector<float> competence;         // C
  std::vector<float> learning_progress;  // LP (as the selector defines it)
  std::vector<float> probability;        // module selection probability (p_LP or p_CLP)
};

class Agent {
 public:
  virtual ~Agent() = default;

  // Module for the next training episode that is not a self-evaluation.
  virtual int SelectModule(Rng& rng) = 0;
  // Acting on several threads (a trial with --trial-threads): the loop asks for `lanes` lanes
  // and the agent returns how many it supports, 1 ≤ n ≤ lanes (default 1: its acting keeps
  // state between calls, as a scripted controller's does). The episodes of a rollout call (or
  // an evaluation) then run on n threads at once; each thread's ChooseGoal, BeginEpisode and
  // Act calls carry its own `lane` (0 ≤ lane < n; always 0 on one thread), so an agent keeps
  // one set of acting buffers per lane. Acting must not change what later acting sees: the
  // loop hands the call's episodes to RecordSelfEvaluation and Store afterwards, in slot order,
  // so the results do not depend on n.
  virtual int PrepareLanes(int /*lanes*/) { return 1; }

  // Called after the reset of every episode, with the env's goal for `module` already sampled
  // into `goal` (that module's slot, goal_dim values). An agent that chooses its own goals (the
  // high level of a hierarchical agent) overwrites `goal` and returns true; the episode then
  // pursues, stores and is scored on that goal (Episode::chosen_goal keeps it). `rng` is a
  // stream of its own for this episode. Default: pursue the env's goal.
  virtual bool ChooseGoal(int /*lane*/, int /*module*/, const float* /*obs*/, EpisodeKind /*kind*/,
                          Rng& /*rng*/, float* /*goal*/) {
    return false;
  }
  // Called before the first Act of every episode (stateful policies reset here).
  virtual void BeginEpisode(int /*lane*/, int /*module*/, ActMode /*mode*/) {}
  // Action for `obs` pursuing `goal` (modular goal vector) of `module`; kExploit is noise-free.
  virtual void Act(int lane, const float* obs, int module, const float* goal, ActMode mode,
                   Rng& rng, float* action) = 0;
  // The outcome of a noise-free self-evaluation episode (feeds competence and learning progress).
  virtual void RecordSelfEvaluation(int module, bool success) = 0;
  virtual void Store(const Episode& episode) = 0;
  // After all episodes of a rollout call are stored: refresh selection probabilities.
  virtual void EndRolloutCall() = 0;
  // The gradient steps of one cycle; writes one value per TrainMetricNames() entry.
  virtual void TrainCycle(std::vector<float>& metrics) = 0;

  // A flat (non-modular) agent pursues every module's goal at once: the trial loop then samples
  // and tracks a goal for every module slot, and scores module m's episodes on m's reward.
  virtual bool UsesUnionGoals() const { return false; }

  virtual CurriculumState Curriculum() const = 0;
  virtual std::vector<std::string> TrainMetricNames() const = 0;

  // Checkpoints: one listing of everything the agent has learned and every counter that indexes
  // its random streams (engine/core/state_archive.h), used to save and to load, such that an
  // agent built from the same spec and loaded continues bit-identically to the one saved
  // (between rollout calls, after TrainCycle). Whether an algorithm has it is a property of its
  // registry entry (Registry::Checkpoints); the default throws.
  virtual void ArchiveState(StateArchive& archive);
};

// Everything an agent factory may use: the env (for its layout and pure reward function),
// the trial's schedule and its root seed.
struct AgentContext {
  const ModularGoalEnv& env;
  const ScheduleConfig& schedule;
  uint64_t seed;
  // Cores the agent may use inside the trial (its learners' updates); results do not depend on it.
  int threads = 1;
  // The processes running this trial together (engine/core/team.h; null: this one alone). The
  // agent's DDPG learners share their updates' worker chunks out over it; results do not depend on
  // it.
  Team* team = nullptr;
};

}  // namespace im3hrl::engine
