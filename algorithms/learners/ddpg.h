// algorithms/learners/ddpg.h — the DDPG learner of HER/CURIOUS (docs/algorithms.md).
// Actor π(o, d, g) = max_u·tanh(MLP([norm(o), d, norm(g)])); critic Q = MLP([norm(o), d, norm(g),
// u/max_u]) with linear output; d is the one-hot module descriptor (never normalised); o and g
// are clipped to ±clip_obs before normalisation (or instead of it, normalize = false).
// Update(batch, workers), reference order (baselines ddpg.train: both gradients at the current
// parameters, then both Adam steps):
//   y  = clip(r + γ·Q′(o′, d, g, π′(o′, d, g)))                      no done flag
//   Lq = mean (Q(o, d, g, u) − y)²
//   Lπ = −mean Q(o, d, g, π(o, d, g)) + action_l2·mean over batch and dims of (π/max_u)²
// The batch holds `workers` equal chunks of columns, standing for the reference's workers (the
// replay fills it module by module, so a chunk is not one worker's sample, but the summed
// gradient is the same: each loss is a sum over columns). Each chunk's mean-loss gradient is
// computed on its own, from zero, as each reference worker computes its own; the step uses
// Σ_workers ∇mean_chunk — MpiAdam's sum with scale_grad_by_procs=False — summed in worker order.
// The chunks run on set_threads() OpenMP threads, each with its own copy of the networks; the
// partition into chunks and the order of the sum are fixed, so the bits do not depend on the
// thread count. With set_team() (MPI's data-parallel mode, engine/core/team.h) each process
// computes its block of the chunks and every process receives every chunk's gradient, then sums
// them all in worker order: the same bits on every process, and as in one. UpdateTargets() is the
// Polyak step.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/nn/adam.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/nn/normalizer.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/chunk_reducer.h"
#include "engine/core/rng.h"
#include "engine/core/state_archive.h"
#include "engine/core/team.h"
#include "engine/core/visit.h"

namespace im3hrl::algorithms::learners {

enum class TargetClip { kNonpositive, kNonnegative, kNone };
inline constexpr engine::Choice<TargetClip> kTargetClipNames[] = {
    {"nonpositive", TargetClip::kNonpositive},
    {"nonnegative", TargetClip::kNonnegative},
    {"none", TargetClip::kNone}};

struct DdpgConfig {
  int hidden_layers = 3;
  int hidden_units = 256;
  double gamma = 0.98;
  double polyak = 0.95;
  double actor_lr = 1e-3;
  double critic_lr = 1e-3;
  double action_l2 = 1.0;
  double max_u = 1.0;
  double clip_obs = 200.0;
  // The released CURIOUS code defaults to off, OpenAI HER (and the 2018 CURIOUS) to on
  // (docs/algorithms.md); the statistics are maintained either way.
  bool normalize = true;
  double norm_eps = 0.01;
  double norm_clip = 5.0;
  // Target clip for the reward convention: "nonpositive" ({−1, 0} rewards) → [−1/(1−γ), 0];
  // "nonnegative" ({0, 1} rewards) → [0, 1/(1−γ)]; "none".
  TargetClip target_clip = TargetClip::kNonpositive;
  nn::NnSpec nn;  // the networks' GEMM backend and precision (nn.backend, nn.precision)

  template <typename V>
  void Visit(V& v) {
    v("hidden_layers", hidden_layers);
    v("hidden_units", hidden_units);
    v("gamma", gamma);
    v("polyak", polyak);
    v("actor_lr", actor_lr);
    v("critic_lr", critic_lr);
    v("action_l2", action_l2);
    v("max_u", max_u);
    v("clip_obs", clip_obs);
    v("normalize", normalize);
    v("norm_eps", norm_eps);
    v("norm_clip", norm_clip);
    v("target_clip", target_clip, kTargetClipNames);
    v("nn", nn);
  }
  void Validate() const;
};

// The shape every actor and critic of these learners has: `input` → hidden_layers ×
// hidden_units ReLU → `output` with activation `out`.
nn::MlpConfig NetworkShape(const DdpgConfig& config, int input, int output, nn::Activation out);
// The target clip [low, high] of the config's reward convention (target_clip).
void TargetBounds(const DdpgConfig& config, float* low, float* high);

// Adds the columns of `raw`, each clipped to ±clip first (the reference's order), to `norm`
// and refreshes its statistics; `column` (raw.rows() floats) is the scratch for one column.
void UpdateClipped(const Eigen::Ref<const Eigen::MatrixXf>& raw, float clip,
                   nn::RunningNormalizer& norm, Eigen::Ref<Eigen::MatrixXf> column);

struct DdpgDims {
  int obs = 0;
  int descriptor = 0;  // one-hot module descriptor (0 for flat HER)
  int goal = 0;
  int action = 0;
  int actor_input() const { return obs + descriptor + goal; }
  int critic_input() const { return actor_input() + action; }
};

struct DdpgUpdateStats {
  double critic_loss = 0;  // mean over all columns of (Q − y)²
  double actor_loss = 0;   // Lπ over all columns
  double q_mean = 0;       // mean Q(o, π(o)) (what the reference logs as the actor's Q)
  double target_mean = 0;  // mean y
};

// One thread's buffers for single-sample acting (Ddpg::Act, GoalProposer::Act): with a set of
// its own per thread, several threads may act at once on one learner.
struct ActBuffers {
  Eigen::VectorXf in, out;
  nn::Mlp::OneBuffers net;
};

class Ddpg {
 public:
  // Initialises actor then critic from `init_rng` (Glorot-uniform, zero biases); the targets
  // start as copies.
  Ddpg(const DdpgConfig& config, const DdpgDims& dims, engine::Rng& init_rng);

  DdpgUpdateStats Update(const replay::TransitionColumns& batch, int workers);
  // Threads for Update's chunks (at most `workers` are used; 1 in a build without OpenMP).
  void set_threads(int threads);
  int threads() const { return threads_; }
  // The processes sharing out Update's chunks (null or a team of one: this process computes all).
  // Every process of the team must call Update with the same batch at the same point.
  // Where the team's ranks share one machine, the chunks' gradients stay in memory they share
  // (engine::Team::ShareMemory) and each rank sums its slice of them: no chunk is copied. What
  // it reads of the other ranks' writes is counted as the team's (Team::CountSharedRead).
  void set_team(engine::Team* team) { team_ = team; }
  // Goal slots [first, second) of each module (descriptor index): when set, every actor and
  // critic input has its normalised goal entries outside the slot of its descriptor's module set
  // to 0 (a column with no module set keeps them). Empty: no masking (the default).
  void set_goal_mask(std::vector<std::pair<int, int>> slots);
  engine::Team* team() const { return team_; }

  void UpdateTargets();  // target ← polyak·target + (1 − polyak)·main, actor and critic

  // Deterministic action (noise is the caller's): obs, descriptor, goal → action (action dims).
  void Act(const float* obs, const float* descriptor, const float* goal, float* action) {
    Act(obs, descriptor, goal, action, act_);
  }
  // The same with the caller's buffers (the same bits): const, so threads may act at once.
  void Act(const float* obs, const float* descriptor, const float* goal, float* action,
           ActBuffers& buffers) const;

  // Deterministic actions of many states at once (columns of o, d, g → columns of `action`,
  // in [−max_u, max_u]) from the main or the target actor: model rollouts act in batches. The
  // bits may differ from Act's (GEMM vs GEMV summation order). No allocation once warmed up.
  void ActBatch(const nn::ConstMatrixRef& o, const nn::ConstMatrixRef& d,
                const nn::ConstMatrixRef& g, bool target, nn::MatrixRef action);
  // From BeginBatchActing until EndBatchActing the actor (the target's if `target`) is frozen
  // (nn::Mlp::FreezeWeights) and its ActBatch calls spread their columns over the threads
  // (set_threads): each thread forwards a slice of whole column groups (16 on eigen, 256 on
  // onednn: nn::IndependentColumnBlock) on a frozen copy of its own. A column's output depends
  // on that column alone and is computed as in the whole batch, so the bits are those of one
  // thread. Model rollouts act this way. A Begin that throws leaves nothing frozen.
  void BeginBatchActing(bool target);
  void EndBatchActing();
  // ActBatch's actions on `actor` (a copy of this learner's actor or target actor, frozen or
  // not) with `input` as its buffer, on the calling thread: const, so threads with copies of
  // their own may act at once (FGRS's worker chunks). The bits of ActBatch on the same weights.
  void ActBatchOn(nn::Mlp& actor, Eigen::MatrixXf& input, const nn::ConstMatrixRef& o,
                  const nn::ConstMatrixRef& d, const nn::ConstMatrixRef& g,
                  nn::MatrixRef action) const;

  // Normaliser statistics from raw o and g columns (clipped to ±clip_obs first, as the
  // reference); the new statistics take effect at once (reference recompute_stats).
  void UpdateNormalizers(const Eigen::Ref<const Eigen::MatrixXf>& o,
                         const Eigen::Ref<const Eigen::MatrixXf>& g);

  // Q(o, d, g, u) of the main critic for every column of `batch` (1 × n), for diagnostics/tests.
  nn::ConstMatrixMap EvaluateQ(const replay::TransitionColumns& batch);

  const DdpgConfig& config() const { return config_; }
  const DdpgDims& dims() const { return dims_; }
  float target_low() const { return target_low_; }
  float target_high() const { return target_high_; }
  nn::Mlp& actor() { return actor_; }
  nn::Mlp& critic() { return critic_; }
  nn::Mlp& target_actor() { return target_actor_; }
  nn::Mlp& target_critic() { return target_critic_; }
  const nn::Adam& actor_adam() const { return actor_adam_; }
  const nn::Adam& critic_adam() const { return critic_adam_; }
  nn::RunningNormalizer& obs_normalizer() { return obs_norm_; }
  nn::RunningNormalizer& goal_normalizer() { return goal_norm_; }
  const nn::RunningNormalizer& obs_normalizer() const { return obs_norm_; }

  // The networks, their targets, optimisers and normalisers; bit-exact round trip.
  void Archive(engine::StateArchive& a);

 private:
  // One thread's copy of the four networks and its buffers for one chunk (Update).
  struct ChunkWorkspace {
    nn::Mlp actor, critic, target_actor, target_critic;
    Eigen::MatrixXf input, next_input, clipped, target, grad_q, grad_pi;
  };
  struct ChunkSums {
    double critic = 0, q_pi = 0, l2 = 0, target = 0;
  };
  // Writes [pre(o), d, pre(g)] of columns [begin, begin + n) into the top rows of `input`;
  // `clipped` is scratch of at least max(obs, goal) × n.
  void FillStateRows(const Eigen::MatrixXf& o, const replay::TransitionColumns& batch, int begin,
                     int n, Eigen::Ref<Eigen::MatrixXf> input,
                     Eigen::Ref<Eigen::MatrixXf> clipped) const;
  // Both gradients of columns [begin, begin + n) into ws's networks (zeroed first).
  void RunChunk(ChunkWorkspace& ws, const replay::TransitionColumns& batch, int begin, int n,
                ChunkSums& sums) const;
  void EnsureBatch(int n);
  // Zeroes the goal rows outside each column's module slot (set_goal_mask) in actor inputs.
  void MaskGoals(Eigen::Ref<Eigen::MatrixXf> input) const;
  // The actor's input of ActBatch (clipped, normalised o and g, and d) in `buffer`'s left n.
  nn::MatrixRef ActInput(const nn::ConstMatrixRef& o, const nn::ConstMatrixRef& d,
                         const nn::ConstMatrixRef& g, nn::MatrixRef action,
                         Eigen::MatrixXf& buffer) const;

  DdpgConfig config_;
  DdpgDims dims_;
  float target_low_ = 0;
  float target_high_ = 0;
  nn::Mlp actor_, critic_, target_actor_, target_critic_;
  nn::Adam actor_adam_, critic_adam_;
  nn::RunningNormalizer obs_norm_, goal_norm_;

  // Workspace of EvaluateQ and the normaliser updates.
  int capacity_ = 0;
  Eigen::MatrixXf input_;    // critic input at (o, u), top rows = actor input at o
  Eigen::MatrixXf clipped_;  // clip(o) or clip(g) before normalisation
  // Update's: one workspace per thread, each chunk's gradients (a column per chunk) and sums.
  int threads_ = 1;
  engine::Team* team_ = nullptr;
  std::vector<std::pair<int, int>> goal_slots_;  // set_goal_mask's; empty: no mask
  std::vector<ChunkWorkspace> chunk_ws_;
  engine::ChunkReducer reducer_{{}, 0};  // the chunks' gradients and loss sums, summed
  ActBuffers act_;                       // Act's own buffers
  Eigen::MatrixXf act_batch_in_;         // ActBatch's actor input
  int batch_acting_ = -1;    // BeginBatchActing's: -1 none, 0 the actor, 1 the target actor
  int act_copies_used_ = 0;  // of act_copies_: the batch-acting threads beyond the first
  std::vector<nn::Mlp> act_copies_;
};

}  // namespace im3hrl::algorithms::learners
