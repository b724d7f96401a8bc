// algorithms/models/model_rollout.h — many short imagined rollouts of a DynamicsModel, advanced
// together: the engine behind FGRS (IM3HRL paper, Algorithm 1, steps 3–5).
// Run() takes n start states (the replayed s_{t+1}, S × n), a horizon h_j ≥ 0 and a member per
// column (kept for the whole rollout: PETS TS∞, the paper's choice), and writes each column's
// goal state and the number of model steps it took. Every step makes ONE batched policy call and
// ONE batched PredictNextState over the still-active columns; a column leaves the active set as
// soon as it is done, so a step costs only the columns still rolling.
//   goal state, kLast:    the state after h_j steps (h_j = 0: the start state itself). Paper.
//   goal state, kUniform: the state after k_j ~ U{0..h_j} steps; only k_j steps are run. MHER.
//   disagreement stop:    at step t, after the policy acted, a column whose MemberDisagreement on
//                         (ŝ_t, â_t) exceeds the threshold (or is NaN) ends with ŝ_t, having
//                         taken t steps: its next prediction is not trusted (MBPO-style).
//   clipping:             every imagined state is clipped to [clip_low, clip_high] after each
//                         step (the start state is real data and is never clipped).
// Randomness comes only from the rng passed in, in this fixed order: (1) for kUniform,
// k_j = rng.UniformInt(h_j + 1) for j = 0..n−1, one draw per column, before the first step;
// (2) then, step by step, whatever the model draws for kSample over the active columns in active
// order (GaussianEnsemble: S normals per column, column-major). The policy uses its own streams.
// Active order: grouped by member (ascending), then by column index, and kept as columns drop
// out. The grouping keeps each member's forward pass wide (GaussianEnsemble splits its 256-column
// chunks by member); the policy sees column indices, so the order is otherwise immaterial.
// Workspaces grow to the largest n seen; later calls with n no larger allocate nothing.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "algorithms/models/dynamics_model.h"
#include "algorithms/nn/activation.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::models {

// The caller's actor, batched. It knows each column's goal and module by the column index.
class RolloutPolicy {
 public:
  virtual ~RolloutPolicy() = default;
  // active_columns[c] is the Run() column whose current state is states.col(c) (S × active);
  // write that column's action into actions.col(c) (A × active).
  virtual void Act(const std::vector<int>& active_columns, const nn::ConstMatrixRef& states,
                   nn::MatrixRef actions) = 0;
};

enum class GoalStep { kLast, kUniform };

struct RolloutOptions {
  PredictMode mode = PredictMode::kSample;  // the paper's probabilistic members
  double disagreement_threshold = 0;        // 0: off
  Eigen::VectorXf clip_low;                 // both empty: off; else both S long, low ≤ high
  Eigen::VectorXf clip_high;
  GoalStep goal_step = GoalStep::kLast;

  void Validate() const;  // throws engine::ConfigError
};

class ModelRollout {
 public:
  // The model must outlive the rollout engine.
  explicit ModelRollout(DynamicsModel& model);

  // start_state S × n; horizon and member n each; end_state S × n, which may be start_state
  // itself (every start is read before any end is written); steps_taken is resized to n. rng may
  // be null only with kMean and kLast.
  void Run(const nn::ConstMatrixRef& start_state, const std::vector<int>& horizon,
           const std::vector<int>& member, RolloutPolicy& policy, const RolloutOptions& options,
           engine::Rng* rng, nn::MatrixRef end_state, std::vector<int>* steps_taken);

 private:
  void Reserve(int n);
  // Keeps the active slots c with keep(c) (in order), moving their state/action columns down.
  template <typename Keep>
  int Compact(int active, Eigen::MatrixXf& state, Eigen::MatrixXf* action, Keep keep);

  DynamicsModel* model_;
  int capacity_ = 0;
  Eigen::MatrixXf state_;           // S × active: current states, in active order
  Eigen::MatrixXf next_;            // S × active: predicted next states
  Eigen::MatrixXf action_;          // A × active
  Eigen::MatrixXf spread_;          // 1 × active: member disagreement
  std::vector<int> target_;         // per column: the steps it is to take
  std::vector<int> active_;         // per active slot: its column
  std::vector<int> active_member_;  // per active slot: its column's member
  std::vector<int> member_start_;   // counting sort by member
};

}  // namespace im3hrl::algorithms::models
