// algorithms/learners/goal_proposer.h — the high level π_h of IM3HRL's modular hierarchy (MHA).
// The actor proposes a goal for the selected module: u = tanh(MLP([norm(o), d])) ∈ [−1, 1]^G
// (G = the modular goal vector's size), mapped by the env's affine goal map g = offset + scale·u
// (ModularGoalEnv::GoalMap; scale is zero outside the module's slot). The critic is
// Q_h(o, d, g) = MLP([norm(o), d, norm(g)]), linear output. Update on rows (o, d, g, r, o2),
// as the paper's eq. 17–18 write it:
//   y  = clip(r + γ·Q_h′(o2, d, g))      bootstrap: the same g at o2 — a goal-value function
//   y  = clip(r)                          no bootstrap: one row per proposal, r its outcome at T
//   Lq = mean (Q_h(o, d, g) − y)²
//   Lπ = −mean Q_h(o, d, offset + scale·π(o, d)) + action_l2·mean over set dims of u²
// As in Ddpg: the batch is `workers` chunks whose mean-loss gradients are summed, both gradients
// at the current parameters, then both Adam steps; UpdateTargets() is the Polyak step. The
// derivative of the goal normaliser is taken as 1/σ (its ±clip is ignored in the actor gradient).
// Summation (set_worker_chunks): off, the chunks' gradients accumulate in the networks one after
// the other in one thread (the bits of every result before the option existed); on, each chunk's
// gradient is computed on its own and the chunks are summed in worker order by ChunkReducer, so
// the chunks share out over set_threads() threads and set_team() ranks with the same bits.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "algorithms/learners/ddpg.h"
#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/nn/normalizer.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/chunk_reducer.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::learners {

// Rows for the high level: the low level's columns (o, o2, g, descriptor, r; u unused) and, per
// column, the goal map of its module at o (offset, scale: G × n).
struct ProposerBatch {
  const replay::TransitionColumns* rows = nullptr;
  Eigen::MatrixXf offset, scale;
};

struct ProposerStats {
  double critic_loss = 0;
  double q_mean = 0;  // mean Q_h of the actor's proposals
};

class GoalProposer {
 public:
  // `dims`: obs, descriptor, goal (= G); dims.action is ignored (the action is u ∈ [−1, 1]^G).
  // Shapes and hyperparameters from `config` (hidden layers, lr, γ, polyak, action_l2, clip_obs,
  // normaliser, target clip), initialised from `init_rng` (Glorot-uniform, actor then critic).
  GoalProposer(const DdpgConfig& config, const DdpgDims& dims, engine::Rng& init_rng);

  // With a team, every rank calls Update at the same point; a rank reads only its block of the
  // chunks (engine::Team::MyBlock), so the other chunks' rows may hold anything.
  ProposerStats Update(const ProposerBatch& batch, int workers, bool bootstrap);
  void UpdateTargets();
  void set_worker_chunks(bool on) { worker_chunks_ = on; }
  void set_threads(int threads);  // worker chunks only: at most `workers` are used
  void set_team(engine::Team* team) { team_ = team; }  // worker chunks only

  // u = π_h(o, d) ∈ [−1, 1]^G, noise-free (the caller explores and maps it to a goal).
  void Act(const float* obs, const float* descriptor, float* u) {
    Act(obs, descriptor, u, ws_.act);
  }
  // The same with the caller's buffers (the same bits): const, so threads may act at once.
  void Act(const float* obs, const float* descriptor, float* u, ActBuffers& buffers) const;
  // Q_h(o, d, g) of the main critic, one sample (diagnostics and tests).
  float Value(const float* obs, const float* descriptor, const float* goal);

  // Normaliser statistics from raw o and g columns (clipped to ±clip_obs), as Ddpg.
  void UpdateNormalizers(const Eigen::Ref<const Eigen::MatrixXf>& o,
                         const Eigen::Ref<const Eigen::MatrixXf>& g);

  nn::Mlp& actor() { return actor_; }
  nn::Mlp& critic() { return critic_; }
  // Networks, optimisers and normalisers, bit-exact (as Ddpg::Archive).
  void Archive(engine::StateArchive& a);
  const DdpgDims& dims() const { return dims_; }

 private:
  // One chunk's buffers, sized once to the largest chunk.
  struct ChunkBuffers {
    int capacity = 0;
    Eigen::MatrixXf input, next_input, goal, target, grad_q, grad_u, clipped;
    void Ensure(const DdpgDims& dims, int n);
  };
  // A thread's copy of the networks a chunk's gradients need (worker chunks).
  struct ChunkWorkspace {
    nn::Mlp actor, critic, target_critic;
    ChunkBuffers buffers;
  };
  struct ChunkSums {
    double critic = 0, q = 0;
  };
  void FillObs(const Eigen::MatrixXf& o, const Eigen::MatrixXf& d, int begin, int n,
               Eigen::Ref<Eigen::MatrixXf> clipped, Eigen::Ref<Eigen::MatrixXf> input) const;
  void FillGoal(const Eigen::Ref<const Eigen::MatrixXf>& g, Eigen::Ref<Eigen::MatrixXf> clipped,
                Eigen::Ref<Eigen::MatrixXf> rows) const;
  // Both gradients of columns [begin, begin + n), added to `actor`'s and `critic`'s.
  ChunkSums RunChunk(nn::Mlp& actor, nn::Mlp& critic, nn::Mlp& target_critic, ChunkBuffers& b,
                     const ProposerBatch& batch, int begin, int n, bool bootstrap) const;
  void ReduceWorkerChunks(const ProposerBatch& batch, int workers, bool bootstrap, ChunkSums& sums);

  DdpgConfig config_;
  DdpgDims dims_;
  float target_low_ = 0, target_high_ = 0;
  nn::Mlp actor_, critic_, target_critic_;
  nn::Adam actor_adam_, critic_adam_;
  nn::RunningNormalizer obs_norm_, goal_norm_;

  // Scratch of Update, Value and Act, apart from the learned state above: nothing in it outlives
  // a call or is checkpointed. Sized once to the largest batch.
  struct Workspace {
    ChunkBuffers chunk;      // Update's, one chunk after the other
    Eigen::VectorXf one_in;  // Value's input; its size is also Act's
    ActBuffers act;          // Act's own buffers
  };
  Workspace ws_;
  bool worker_chunks_ = false;
  int threads_ = 1;
  engine::Team* team_ = nullptr;
  std::vector<ChunkWorkspace> chunk_ws_;  // worker chunks: one per thread
  engine::ChunkReducer reducer_{{}, 0};
};

}  // namespace im3hrl::algorithms::learners
