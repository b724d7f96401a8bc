#include "algorithms/learners/goal_proposer.h"

#include <algorithm>
#include <limits>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"

namespace im3hrl::algorithms::learners {

GoalProposer::GoalProposer(const DdpgConfig& config, const DdpgDims& dims, engine::Rng& init_rng)
    : config_(config), dims_(dims) {
  config_.Validate();
  IM3HRL_DEMAND(dims.obs >= 1 && dims.goal >= 1,
                "goal proposer dims obs " << dims.obs << ", goal " << dims.goal);
  const int state = dims.obs + dims.descriptor;
  const nn::GemmConfig gemm = config_.nn.Resolve();
  actor_ = nn::Mlp(NetworkShape(config_, state, dims.goal, nn::Activation::kTanh), gemm);
  actor_.InitGlorotUniform(init_rng);
  critic_ = nn::Mlp(NetworkShape(config_, state + dims.goal, 1, nn::Activation::kLinear), gemm);
  critic_.InitGlorotUniform(init_rng);
  target_critic_ = critic_;
  actor_adam_ = nn::Adam(actor_.num_params(), nn::AdamConfig{config_.actor_lr});
  critic_adam_ = nn::Adam(critic_.num_params(), nn::AdamConfig{config_.critic_lr});
  const nn::NormalizerConfig norm{config_.norm_eps, config_.norm_clip};
  obs_norm_ = nn::RunningNormalizer(dims.obs, norm);
  goal_norm_ = nn::RunningNormalizer(dims.goal, norm);
  TargetBounds(config_, &target_low_, &target_high_);  // the reward convention, as Ddpg
  ws_.one_in.resize(state + dims.goal);
  reducer_ = engine::ChunkReducer({actor_.num_params(), critic_.num_params()}, 2);
}

void GoalProposer::set_threads(int threads) {
  IM3HRL_DEMAND(threads >= 1, "goal proposer threads must be >= 1, got " << threads);
  threads_ = engine::UsableThreads(threads);
}

void GoalProposer::ChunkBuffers::Ensure(const DdpgDims& dims, int n) {
  if (n <= capacity) return;
  capacity = n;
  const int rows = dims.obs + dims.descriptor + dims.goal;
  input.resize(rows, n);
  next_input.resize(rows, n);
  goal.resize(dims.goal, n);
  target.resize(1, n);
  grad_q.resize(1, n);
  grad_u.resize(dims.goal, n);
  clipped.resize(std::max(dims.obs, dims.goal), n);
}

void GoalProposer::FillObs(const Eigen::MatrixXf& o, const Eigen::MatrixXf& d, int begin, int n,
                           Eigen::Ref<Eigen::MatrixXf> clipped_rows,
                           Eigen::Ref<Eigen::MatrixXf> input) const {
  const float clip = static_cast<float>(config_.clip_obs);
  auto clipped = clipped_rows.topLeftCorner(dims_.obs, n);
  clipped = o.middleCols(begin, n).cwiseMax(-clip).cwiseMin(clip);
  if (config_.normalize) {
    obs_norm_.Normalize(clipped, input.topRows(dims_.obs));
  } else {
    input.topRows(dims_.obs) = clipped;
  }
  input.middleRows(dims_.obs, dims_.descriptor) = d.middleCols(begin, n);
}

void GoalProposer::FillGoal(const Eigen::Ref<const Eigen::MatrixXf>& g,
                            Eigen::Ref<Eigen::MatrixXf> clipped_rows,
                            Eigen::Ref<Eigen::MatrixXf> rows) const {
  const float clip = static_cast<float>(config_.clip_obs);
  auto clipped = clipped_rows.topLeftCorner(dims_.goal, g.cols());
  clipped = g.cwiseMax(-clip).cwiseMin(clip);
  if (config_.normalize) {
    goal_norm_.Normalize(clipped, rows);
  } else {
    rows = clipped;
  }
}

ProposerStats GoalProposer::Update(const ProposerBatch& batch, int workers, bool bootstrap) {
  const replay::TransitionColumns& rows = *batch.rows;
  const int total = rows.size();
  const int G = dims_.goal;
  IM3HRL_DEMAND(workers >= 1 && total >= workers && total % workers == 0,
                "goal proposer batch of " << total << " columns for " << workers << " workers");
  IM3HRL_DEMAND(rows.o.rows() == dims_.obs && rows.g.rows() == G &&
                    rows.descriptor.rows() == dims_.descriptor && batch.offset.rows() == G &&
                    batch.scale.rows() == G && batch.offset.cols() == total &&
                    batch.scale.cols() == total,
                "goal proposer batch shapes do not match its dims");
  const int n = total / workers;
  ChunkSums sums;
  if (worker_chunks_) {
    ReduceWorkerChunks(batch, workers, bootstrap, sums);
  } else {
    ws_.chunk.Ensure(dims_, n);
    actor_.ZeroGradients();
    critic_.ZeroGradients();
    for (int w = 0; w < workers; ++w) {
      const ChunkSums chunk =
          RunChunk(actor_, critic_, target_critic_, ws_.chunk, batch, w * n, n, bootstrap);
      sums.critic += chunk.critic;
      sums.q += chunk.q;
    }
  }
  critic_adam_.Step(critic_.params(), critic_.grads());
  actor_adam_.Step(actor_.params(), actor_.grads());
  return {sums.critic / total, sums.q / total};
}

// Each chunk's gradients in a thread's copy of the networks, summed in worker order over the
// threads and the team's ranks (engine/core/chunk_reducer.h), as Ddpg::Update.
void GoalProposer::ReduceWorkerChunks(const ProposerBatch& batch, int workers, bool bootstrap,
                                      ChunkSums& sums) {
  const int n = batch.rows->size() / workers;
  const int threads = std::min(threads_, workers);
  while (static_cast<int>(chunk_ws_.size()) < threads) {
    ChunkWorkspace& ws = chunk_ws_.emplace_back();
    ws.actor = actor_;
    ws.critic = critic_;
    ws.target_critic = target_critic_;
  }
  engine::ParallelFor(threads, threads, engine::Spread::kStatic, [&](int t, int) {
    ChunkWorkspace& ws = chunk_ws_[t];
    ws.buffers.Ensure(dims_, n);
    ws.actor.params() = actor_.params();
    ws.critic.params() = critic_.params();
    ws.target_critic.params() = target_critic_.params();
  });
  reducer_.Reduce(
      workers, threads, team_,
      [&](int t, int w, double* scalars) {
        ChunkWorkspace& ws = chunk_ws_[t];
        ws.actor.ZeroGradients();
        ws.critic.ZeroGradients();
        const ChunkSums chunk =
            RunChunk(ws.actor, ws.critic, ws.target_critic, ws.buffers, batch, w * n, n, bootstrap);
        scalars[0] = chunk.critic;
        scalars[1] = chunk.q;
      },
      [&](int t, int v) {
        return v == 0 ? chunk_ws_[t].actor.grads().data() : chunk_ws_[t].critic.grads().data();
      },
      {actor_.grads().data(), critic_.grads().data()});
  for (int w = 0; w < workers; ++w) {
    sums.critic += reducer_.chunk_scalar(w, 0);
    sums.q += reducer_.chunk_scalar(w, 1);
  }
}

GoalProposer::ChunkSums GoalProposer::RunChunk(nn::Mlp& actor, nn::Mlp& critic,
                                               nn::Mlp& target_critic, ChunkBuffers& b,
                                               const ProposerBatch& batch, int begin, int n,
                                               bool bootstrap) const {
  const replay::TransitionColumns& rows = *batch.rows;
  const int s = dims_.obs + dims_.descriptor, G = dims_.goal;
  const float gamma = static_cast<float>(config_.gamma);
  const float inv_n = 1.0f / static_cast<float>(n);
  ChunkSums sums;
  auto in = b.input.leftCols(n);
  auto y = b.target.leftCols(n);
  auto grad_q = b.grad_q.leftCols(n);
  if (bootstrap) {  // y = clip(r + γ·Q_h′(o2, d, g)): the same goal one step later
    auto next_in = b.next_input.leftCols(n);
    FillObs(rows.o2, rows.descriptor, begin, n, b.clipped, next_in);
    FillGoal(rows.g.middleCols(begin, n), b.clipped, next_in.bottomRows(G));
    y = (rows.r.middleCols(begin, n) + gamma * target_critic.Forward(next_in))
            .cwiseMax(target_low_)
            .cwiseMin(target_high_);
  } else {
    y = rows.r.middleCols(begin, n).cwiseMax(target_low_).cwiseMin(target_high_);
  }

  FillObs(rows.o, rows.descriptor, begin, n, b.clipped, in);
  FillGoal(rows.g.middleCols(begin, n), b.clipped, in.bottomRows(G));
  const nn::ConstMatrixMap q = critic.Forward(in);
  grad_q = q - y;
  sums.critic = grad_q.cast<double>().squaredNorm();
  grad_q *= 2.0f * inv_n;
  critic.Backward(grad_q);

  // Actor through the critic: g = offset + scale·u, ∂g/∂u = scale, ∂norm(g)/∂g ≈ 1/σ.
  const nn::ConstMatrixMap u = actor.Forward(in.topRows(s));
  auto offset = batch.offset.middleCols(begin, n);
  auto scale = batch.scale.middleCols(begin, n);
  auto goal = b.goal.leftCols(n);
  goal = offset + scale.cwiseProduct(u);
  FillGoal(goal, b.clipped, in.bottomRows(G));
  const nn::ConstMatrixMap q_pi = critic.Forward(in);
  sums.q = q_pi.cast<double>().sum();
  grad_q.setConstant(-inv_n);
  auto grad_u = b.grad_u.leftCols(n);
  grad_u = critic.InputGradient(grad_q, s, G);
  if (config_.normalize) {
    grad_u.array().colwise() /= goal_norm_.stddev().array();
  }
  grad_u = grad_u.cwiseProduct(scale);
  const float l2 = static_cast<float>(2.0 * config_.action_l2 * inv_n);
  for (int j = 0; j < n; ++j) {
    int set = 0;
    for (int i = 0; i < G; ++i) set += scale(i, j) != 0.0f ? 1 : 0;
    if (set == 0) continue;
    for (int i = 0; i < G; ++i) {
      if (scale(i, j) != 0.0f) grad_u(i, j) += l2 / static_cast<float>(set) * u(i, j);
    }
  }
  actor.Backward(grad_u);
  return sums;
}

void GoalProposer::UpdateTargets() {
  nn::PolyakUpdate(target_critic_.params(), critic_.params(), config_.polyak);
}

void GoalProposer::Act(const float* obs, const float* descriptor, float* u,
                       ActBuffers& buffers) const {
  const float clip = static_cast<float>(config_.clip_obs);
  if (buffers.in.size() < ws_.one_in.size()) buffers.in.resize(ws_.one_in.size());
  float* x = buffers.in.data();
  for (int i = 0; i < dims_.obs; ++i) x[i] = std::min(std::max(obs[i], -clip), clip);
  if (config_.normalize) obs_norm_.NormalizeOne(x, x);
  std::copy(descriptor, descriptor + dims_.descriptor, x + dims_.obs);
  actor_.ForwardOne(x, u, buffers.net);
}

float GoalProposer::Value(const float* obs, const float* descriptor, const float* goal) {
  const float clip = static_cast<float>(config_.clip_obs);
  float* x = ws_.one_in.data();
  for (int i = 0; i < dims_.obs; ++i) x[i] = std::min(std::max(obs[i], -clip), clip);
  float* xg = x + dims_.obs + dims_.descriptor;
  for (int i = 0; i < dims_.goal; ++i) xg[i] = std::min(std::max(goal[i], -clip), clip);
  if (config_.normalize) {
    obs_norm_.NormalizeOne(x, x);
    goal_norm_.NormalizeOne(xg, xg);
  }
  std::copy(descriptor, descriptor + dims_.descriptor, x + dims_.obs);
  float q = 0;
  critic_.ForwardOne(x, &q);
  return q;
}

void GoalProposer::UpdateNormalizers(const Eigen::Ref<const Eigen::MatrixXf>& o,
                                     const Eigen::Ref<const Eigen::MatrixXf>& g) {
  IM3HRL_DEMAND(o.rows() == dims_.obs && g.rows() == dims_.goal, "normaliser update shapes");
  const float clip = static_cast<float>(config_.clip_obs);
  ws_.chunk.Ensure(dims_, 1);
  UpdateClipped(o, clip, obs_norm_, ws_.chunk.clipped.topLeftCorner(dims_.obs, 1));
  UpdateClipped(g, clip, goal_norm_, ws_.chunk.clipped.topLeftCorner(dims_.goal, 1));
}

void GoalProposer::Archive(engine::StateArchive& a) {
  a.Child("actor", actor_);
  a.Child("critic", critic_);
  a.Child("target_critic", target_critic_);
  a.Child("actor_adam", actor_adam_);
  a.Child("critic_adam", critic_adam_);
  a.Child("obs_norm", obs_norm_);
  a.Child("goal_norm", goal_norm_);
}

}  // namespace im3hrl::algorithms::learners
