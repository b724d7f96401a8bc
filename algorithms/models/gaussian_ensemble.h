// algorithms/models/gaussian_ensemble.h — PETS/MBPO-style bootstrapped probabilistic dynamics
// model. B members (default 5), each an MLP (default 4 × 200 swish) from standardised [state;
// action] to the mean and raw log-variance of the state delta s′ − s (targets are not normalised).
// Variance soft bounds, with maxlv/minlv (one per state dim) learned and shared by all members:
//   lv = maxlv − softplus(maxlv − raw);  lv = minlv + softplus(lv − minlv)
// Per-member loss (Gaussian NLL averaged over batch and dims, no ½ and no constant):
//   mean((μ − y)²·exp(−lv)) + mean(lv)  + Σ_layers decay_l·‖W_l‖²/2
// plus, once per optimiser step, 0.01·Σ maxlv − 0.01·Σ minlv. Train() is PETS's loop (scaler
// re-fit, per-member bootstrap resample, rows reshuffled every epoch, one joint step of all
// members per minibatch); TrainStep() is one step of one member (MHER-style budgets).
// It is the DynamicsModel that imagined rollouts (ModelRollout, FGRS) query.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "algorithms/models/dynamics_model.h"
#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::models {

// PETS: N(0, 1/(2√fan_in)²) truncated; or Glorot's uniform.
enum class MemberInit { kTruncatedNormal, kGlorotUniform };
inline constexpr engine::Choice<MemberInit> kMemberInitNames[] = {
    {"truncated_normal", MemberInit::kTruncatedNormal},
    {"glorot_uniform", MemberInit::kGlorotUniform}};
inline constexpr engine::Choice<nn::Activation> kHiddenActivationNames[] = {
    {"relu", nn::Activation::kRelu},
    {"tanh", nn::Activation::kTanh},
    {"swish", nn::Activation::kSwish},
    {"linear", nn::Activation::kLinear}};

struct GaussianEnsembleConfig {
  int members = 5;
  std::vector<int> hidden_units = {200, 200, 200, 200};
  nn::Activation activation = nn::Activation::kSwish;
  MemberInit init = MemberInit::kTruncatedNormal;
  double learning_rate = 1e-3;
  // One coefficient per weight layer (hidden layers, then output) or empty for none. PETS
  // halfcheetah / MBPO: [2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4].
  std::vector<double> weight_decay;
  double max_logvar_init = 0.5;
  double min_logvar_init = -10.0;
  double logvar_bound_penalty = 0.01;
  nn::NnSpec nn;  // the members' GEMM backend and precision (nn.backend, nn.precision)

  template <typename V>
  void Visit(V& v) {
    v("members", members);
    v("hidden_units", hidden_units);
    v("activation", activation, kHiddenActivationNames);
    v("init", init, kMemberInitNames);
    v("learning_rate", learning_rate);
    v("weight_decay", weight_decay);
    v("max_logvar_init", max_logvar_init);
    v("min_logvar_init", min_logvar_init);
    v("logvar_bound_penalty", logvar_bound_penalty);
    v("nn", nn);
  }
  void Validate() const;
};

// Transitions as columns: state and next_state (S × n), action (A × n).
struct TransitionSet {
  Eigen::MatrixXf state;
  Eigen::MatrixXf action;
  Eigen::MatrixXf next_state;
  int size() const { return static_cast<int>(state.cols()); }
};

struct EnsembleTrainOptions {
  int epochs = 5;       // PETS NN_TRAIN_CFG
  int batch_size = 32;  // PETS 32, MBPO 256
  int max_batches = 0;  // stop after this many minibatch steps in total (0: no limit)
};

class GaussianEnsemble : public DynamicsModel {
 public:
  GaussianEnsemble(const GaussianEnsembleConfig& config, int state_dim, int action_dim,
                   engine::Rng& init_rng);

  int members() const override { return static_cast<int>(members_.size()); }
  int state_dim() const override { return state_dim_; }
  int action_dim() const override { return action_dim_; }

  // Input standardisation from data (per-dimension mean and population std, σ < 1e-12 → 1).
  void FitInputScaler(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action);

  // PETS training loop on all of `data`; draws bootstrap and shuffle indices from `rng`.
  // Returns the mean member NLL over the last epoch's minibatches.
  double Train(const TransitionSet& data, const EnsembleTrainOptions& options, engine::Rng& rng);
  // One optimiser step of `member` (and of the shared bounds) on one minibatch; returns its NLL.
  double TrainStep(int member, const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                   const nn::ConstMatrixRef& next_state);

  // Mean and bounded log-variance of the delta, (S × n) each.
  void PredictDelta(int member, const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                    nn::MatrixRef mean, nn::MatrixRef logvar);
  // next = s + μ, or s + μ + exp(lv/2)·ε with ε ~ N(0, 1) drawn from `rng` in column-major order.
  // member_of_column[j] picks the member for column j (one random member per rollout: PETS TS∞ /
  // the IM3HRL paper). next_state may not alias state.
  // The members run on set_threads() OpenMP threads, each on its own columns in the same
  // 256-column batches as on one thread, so the bits do not depend on the thread count.
  void PredictNextState(const std::vector<int>& member_of_column, const nn::ConstMatrixRef& state,
                        const nn::ConstMatrixRef& action, PredictMode mode, engine::Rng* rng,
                        nn::MatrixRef next_state) override;
  void set_threads(int threads);  // 1 in a build without OpenMP
  void Reserve(int columns) override;
  // Std over members of the mean delta (= of the mean next state, without the rounding of adding
  // s), by Welford's update over members in float, in 256-column chunks like PredictDelta.
  void MemberDisagreement(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                          nn::MatrixRef out) override;
  void FreezeWeights() override;
  void ThawWeights() override;
  // Mean squared error of the predicted mean delta (over samples and dims): MBPO's holdout metric.
  double HoldoutMse(int member, const TransitionSet& data);

  // The NLL of `member` on one standardised minibatch (returned without the decay term); adds its
  // gradients, weight decay included, to member(m).grads() and bound_grads(). No bound penalty,
  // no step. Exposed for gradient tests.
  double AccumulateGradients(int member, const nn::ConstMatrixRef& normalized_input,
                             const nn::ConstMatrixRef& target_delta);
  void ZeroGradients();
  void AddBoundPenaltyGradient();  // 0.01·Σmaxlv − 0.01·Σminlv
  void Normalize(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                 nn::MatrixRef input) const;

  nn::Mlp& member(int m) { return members_[m]; }
  const nn::Mlp& member(int m) const { return members_[m]; }
  // [maxlv (S); minlv (S)] and their gradients.
  Eigen::VectorXf& bounds() { return bounds_; }
  const Eigen::VectorXf& bounds() const { return bounds_; }
  Eigen::VectorXf& bound_grads() { return bound_grads_; }
  const Eigen::VectorXf& input_mean() const { return input_mean_; }
  const Eigen::VectorXf& input_std() const { return input_std_; }

  void Archive(engine::StateArchive& a);  // members, optimiser states, bounds, scaler; bit-exact
  // What predictions read of `other` (a copy of this ensemble's shape): the members' weights,
  // the bounds and the input scaler. A replica that predicts on another thread (FGRS's worker
  // chunks); its optimiser states are left as they are.
  void CopyParametersFrom(const GaussianEnsemble& other);

 private:
  void StepAll(const std::vector<bool>& stepped);
  // A member's buffers for training, so members can train at once (Train on set_threads()).
  struct TrainScratch {
    int capacity = 0;
    Eigen::MatrixXf input, raw_state, raw_action, target, grad_out, u1, u2, lv;
    Eigen::VectorXf bound_grads;  // this member's term of ∂/∂bounds, added in member order
  };
  void EnsureTrainBatch(TrainScratch& w, int n);
  // AccumulateGradients with `w`'s buffers: the member's bound gradient goes to w.bound_grads.
  double MemberGradients(TrainScratch& w, int member, const nn::ConstMatrixRef& input,
                         const nn::ConstMatrixRef& target);
  void Gather(TrainScratch& w, const TransitionSet& data, const std::vector<int>& index, int begin,
              int count);
  void EnsureBatch(int n);
  // A member's buffers for PredictDelta and PredictNextState, so members can run at once.
  struct MemberScratch {
    Eigen::MatrixXf input, u, lv, state, action, mean, logvar;
    std::vector<int> columns;
  };
  void PredictDeltaWith(MemberScratch& scratch, int member, const nn::ConstMatrixRef& state,
                        const nn::ConstMatrixRef& action, nn::MatrixRef mean, nn::MatrixRef logvar);
  void PredictMemberColumns(int member, int begin, int count,
                            const std::vector<int>& member_of_column,
                            const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                            PredictMode mode, nn::MatrixRef next_state);

  GaussianEnsembleConfig config_;
  int state_dim_ = 0;
  int action_dim_ = 0;
  std::vector<nn::Mlp> members_;
  std::vector<nn::Adam> adams_;
  Eigen::VectorXf bounds_;
  Eigen::VectorXf bound_grads_;
  nn::Adam bounds_adam_;
  Eigen::VectorXf input_mean_;
  Eigen::VectorXf input_std_;

  // Scratch of prediction, training and the diagnostics, apart from the learned state above:
  // nothing in it outlives a call, so a checkpoint or a replica needs none of it.
  struct Workspace {
    int capacity = 0;
    Eigen::MatrixXf input;   // standardised [s; a] (HoldoutMse)
    Eigen::MatrixXf target;  // s′ − s (HoldoutMse)
    Eigen::MatrixXf u2;      // MemberDisagreement's step
    Eigen::MatrixXf mean_buf, logvar_buf;
    Eigen::MatrixXf spread_mean, spread_m2;  // MemberDisagreement's Welford accumulators
    std::vector<std::vector<int>> bootstrap;
    std::vector<MemberScratch> scratch;       // one per member
    std::vector<TrainScratch> train_scratch;  // one per member
    std::vector<double> member_nll;
    Eigen::MatrixXf all_noise;  // PredictNextState's ε, every column
  };
  Workspace ws_;
  int threads_ = 1;
};

}  // namespace im3hrl::algorithms::models
