// algorithms/agents/fgrs.h — FGRS, IM3HRL's Future Goal Relabeling Strategy (paper Algorithm 1).
// For a fraction x of a replayed minibatch, after module substitution, each chosen column
// (s_t, a_t, s_{t+1}) of module m̂:
//   1. h̃ ~ U{1..h_max};  2. g_new = HER "future" goal of m̂ (the replay's own when it relabeled
//   the column, else drawn here at t_f ∈ [t+1, T]);  3. one ensemble member, kept for the whole
//   rollout;  4. from s_{t+1}, h̃ imagined steps with the low-level actor on (g_new, m̂);
//   5. ĝ = f_m̂(ŝ_{t+1+h̃}) (the env's achieved goal of the imagined state);  6. the goal slot of
//   m̂ becomes ĝ and r = R_m̂(ag_{t+1}, ĝ) with the REAL ag_{t+1}.
// The other columns keep CURIOUS's HER relabeling. All chosen columns roll out together
// (models::ModelRollout: one batched actor forward and one batched model forward per step).
// Options against compounding error (defaults = the paper): mean vs sampled predictions, a
// member-disagreement stop, clipping to the observed range, the goal at a uniform rollout step
// (MHER) instead of the last, the target actor and action noise (MHER) instead of the current
// actor without noise.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "algorithms/learners/ddpg.h"
#include "algorithms/models/dynamics_model.h"
#include "algorithms/models/model_rollout.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/replay/episode_store.h"
#include "algorithms/replay/transition_batch.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::agents {

enum class RolloutActor { kCurrent, kTarget };
enum class GoalSource { kModel, kNoise };
inline constexpr engine::Choice<models::PredictMode> kPredictModeNames[] = {
    {"sample", models::PredictMode::kSample}, {"mean", models::PredictMode::kMean}};
inline constexpr engine::Choice<models::GoalStep> kGoalStepNames[] = {
    {"last", models::GoalStep::kLast}, {"uniform", models::GoalStep::kUniform}};
inline constexpr engine::Choice<RolloutActor> kRolloutActorNames[] = {
    {"current", RolloutActor::kCurrent}, {"target", RolloutActor::kTarget}};
inline constexpr engine::Choice<GoalSource> kGoalSourceNames[] = {{"model", GoalSource::kModel},
                                                                  {"noise", GoalSource::kNoise}};

struct FgrsConfig {
  double fraction = 0.8;  // x (paper §V.A; ablated over 0.6–0.9)
  int max_horizon = 30;   // h (paper §V.A)
  models::PredictMode predict = models::PredictMode::kSample;  // probabilistic members, or mean
  double disagreement_threshold = 0;  // > 0: stop a rollout where member means disagree more
  // Clip imagined states to the range seen in real data. On by default (the paper is silent):
  // without it, early rollouts of up to 30 steps diverge to 1e9–1e28 m (docs/im3hrl.md).
  bool clip_to_observed = true;
  models::GoalStep goal_step = models::GoalStep::kLast;  // "last" (Algorithm 1), "uniform" (MHER)
  RolloutActor actor = RolloutActor::kCurrent;           // "current" (paper) or "target" (MHER)
  double action_noise = 0.0;  // Gaussian std × max_u on imagined actions (MHER: 0.2)
  // "model" (the paper) or "noise": the control "HER + goal noise" — no rollout and no model;
  // ĝ = g_new + N(0, goal_noise²·I) in m̂'s goal slot, on the same columns (docs/im3hrl.md).
  GoalSource goal_source = GoalSource::kModel;
  double goal_noise = 0.07;  // metres; 0.07 gives E‖n‖ = 0.112 m in 3-D, FGRS's measured shift

  template <typename V>
  void Visit(V& v) {
    v("fraction", fraction);
    v("max_horizon", max_horizon);
    v("predict", predict, kPredictModeNames);
    v("disagreement_threshold", disagreement_threshold);
    v("clip_to_observed", clip_to_observed);
    v("goal_step", goal_step, kGoalStepNames);
    v("actor", actor, kRolloutActorNames);
    v("action_noise", action_noise);
    v("goal_source", goal_source, kGoalSourceNames);
    v("goal_noise", goal_noise);
  }
  void Validate() const;
};

struct FgrsStats {
  int relabeled = 0;      // FGRS columns
  int fgrs_positive = 0;  // of which with reward 0 (success)
  int her_rows = 0;       // other columns HER relabeled
  int her_positive = 0;
  double goal_shift_sum = 0;   // Σ ‖ĝ − g_new‖ over FGRS columns
  int64_t imagined_steps = 0;  // Σ steps actually rolled out

  FgrsStats& operator+=(const FgrsStats& o) {
    relabeled += o.relabeled;
    fgrs_positive += o.fgrs_positive;
    her_rows += o.her_rows;
    her_positive += o.her_positive;
    goal_shift_sum += o.goal_shift_sum;
    imagined_steps += o.imagined_steps;
    return *this;
  }
};

// Rolls out the low-level actor inside a dynamics model and relabels a minibatch (see above).
class Fgrs {
 public:
  // `model` (the ensemble, or a test double) must outlive this.
  Fgrs(const FgrsConfig& config, const engine::ModularGoalEnv& env, models::DynamicsModel& model);

  // Relabels round(x·n) columns of `batch` in place; `store` holds the batch's episodes; `ddpg`
  // is the low level whose actor acts in the imagined rollouts. Draws from `rng` in this order:
  // the column subset, then per chosen column (ascending) its t_f when the replay kept the
  // episode's goal, h̃ and the member; then, step by step, the imagined actions' noise and the
  // model's samples (models::ModelRollout's order). With goal_source "noise": the subset, then
  // per chosen column its t_f (as above) and its goal_dim normal draws; no rollout.
  FgrsStats Relabel(replay::TransitionBatch& batch, const replay::EpisodeStore& store,
                    learners::Ddpg& ddpg, engine::Rng& rng) {
    return Relabel(batch, 0, batch.size(), store, ddpg, rng);
  }
  // The same on columns [begin, begin + count) alone (one worker's rows: round(x·count) of them,
  // the subset drawn among those columns); the other columns are not read or written.
  FgrsStats Relabel(replay::TransitionBatch& batch, int begin, int count,
                    const replay::EpisodeStore& store, learners::Ddpg& ddpg, engine::Rng& rng);
  // The observed range for clip_to_observed (widened by every call).
  void Observe(const Eigen::Ref<const Eigen::MatrixXf>& obs);

  // The observed range (the only state that outlives a call), for checkpoints.
  void Archive(engine::StateArchive& a);
  // `other`'s observed range (a lane that relabels on another thread takes the main one's).
  void CopyRangeFrom(const Fgrs& other);
  // On: rollouts act with this object's own frozen copy of the ddpg's (target) actor, taken at
  // each call, on the calling thread (Ddpg::ActBatchOn), instead of Ddpg's batch acting, so
  // several Fgrs lanes (each with its own model replica) may relabel at once. The same bits.
  void set_own_actor(bool on) { own_actor_ = on; }

  // The columns the last Relabel call rolled out (ascending).
  const std::vector<int>& chosen() const { return ws_.chosen; }
  // Test hook: when >= 0, every chosen column rolls out exactly this many steps.
  void set_fixed_horizon(int h) { fixed_horizon_ = h; }

 private:
  class ActorPolicy;
  // Relabel's steps, in its draw order.
  // A uniform subset of exactly k of the columns [begin, begin + n).
  void ChooseColumns(int begin, int n, int k, engine::Rng& rng);
  void Reserve(int n);
  void PrepareRollouts(replay::TransitionBatch& batch, const replay::EpisodeStore& store,
                       engine::Rng& rng);
  void RollOut(learners::Ddpg& ddpg, engine::Rng& rng);  // h̃ imagined steps of π_l per column
  void WriteGoals(replay::TransitionBatch& batch, FgrsStats& stats);
  void CountHerRows(const replay::TransitionBatch& batch, int n, FgrsStats& stats) const;

  FgrsConfig config_;
  const engine::ModularGoalEnv& env_;
  models::DynamicsModel& model_;
  engine::EnvLayout layout_;
  int fixed_horizon_ = -1;
  models::ModelRollout rollout_;
  models::RolloutOptions options_;
  bool target_actor_ = false;
  bool noise_goals_ = false;
  bool own_actor_ = false;
  bool actor_copied_ = false;
  nn::Mlp actor_copy_;      // own_actor_: the rollouts' actor
  Eigen::MatrixXf act_in_;  // own_actor_: its input buffer
  // Scratch of one Relabel call, apart from the state (low_, high_, observed_): nothing in it
  // outlives a call or is checkpointed. Sized once to the largest batch.
  struct Workspace {
    std::vector<int> order, chosen, horizon, member, steps_taken;
    Eigen::MatrixXf start, end;
    Eigen::MatrixXf goals, descriptors;  // right halves: the policy's gathered columns
    Eigen::MatrixXf noisy_goals;         // goal_source "noise" only
    std::vector<float> ag;
  };
  Workspace ws_;
  Eigen::VectorXf low_, high_;
  bool observed_ = false;
};

}  // namespace im3hrl::algorithms::agents
