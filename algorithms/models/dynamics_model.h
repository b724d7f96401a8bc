// algorithms/models/dynamics_model.h — what an imagined rollout needs from a learned dynamics
// model: a batched next-state prediction with one ensemble member per column, and the members'
// disagreement, which MBPO-style rollouts use to stop where the model stops being trusted.
// Batches are columns (S × n states, A × n actions). GaussianEnsemble is the real model; tests use
// doubles (e.g. one that replays an episode's stored future), which is why this is an interface.
#pragma once

#include <vector>

#include "algorithms/nn/activation.h"
#include "engine/core/rng.h"

namespace im3hrl::algorithms::models {

// kMean: s + μ. kSample: s + μ + σ·ε (PETS's probabilistic members).
enum class PredictMode { kMean, kSample };

class DynamicsModel {
 public:
  virtual ~DynamicsModel() = default;

  virtual int members() const = 0;
  virtual int state_dim() const = 0;
  virtual int action_dim() const = 0;

  // next_state (S × n) from state (S × n) and action (A × n); member_of_column[j] ∈ [0, members())
  // is the member that predicts column j. `rng` is needed only for kSample (may be null for
  // kMean); an implementation documents the order in which it draws. next_state may not alias
  // state.
  virtual void PredictNextState(const std::vector<int>& member_of_column,
                                const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                                PredictMode mode, engine::Rng* rng, nn::MatrixRef next_state) = 0;

  // out (1 × n): per column, the population std over all members of the predicted mean next
  // state (the spread MBPO's FakeEnv reports), averaged over the S state dims: the mean rather
  // than the max, so that one badly modelled dim among 55 does not end every rollout, and a
  // threshold reads as a typical per-dim spread in state units. Deterministic: no randomness.
  virtual void MemberDisagreement(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                                  nn::MatrixRef out) = 0;

  // Brackets a run of predictions during which the model is not trained (FGRS's rollouts): an
  // implementation may cache what depends only on its weights (GaussianEnsemble: the bf16
  // rounding of its members' weights). Predictions are the same bits either way.
  virtual void FreezeWeights() {}
  virtual void ThawWeights() {}

  // Sizes the workspaces for predictions of up to `columns` columns now, so that later calls
  // allocate nothing (ModelRollout calls it with its number of rollouts).
  virtual void Reserve(int /*columns*/) {}
};

}  // namespace im3hrl::algorithms::models
