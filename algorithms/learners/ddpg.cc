#include "algorithms/learners/ddpg.h"

#include <algorithm>
#include <limits>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/parallel_for.h"

namespace im3hrl::algorithms::learners {
void DdpgConfig::Validate() const {
  using engine::Require;
  Require(hidden_layers >= 1, "hidden_layers", hidden_layers, "must be at least 1");
  Require(hidden_units >= 1, "hidden_units", hidden_units, "must be at least 1");
  Require(gamma >= 0 && gamma < 1, "gamma", gamma, "must be in [0, 1)");
  Require(polyak >= 0 && polyak <= 1, "polyak", polyak, "must be in [0, 1]");
  Require(actor_lr > 0, "actor_lr", actor_lr, "must be positive");
  Require(critic_lr > 0, "critic_lr", critic_lr, "must be positive");
  Require(action_l2 >= 0, "action_l2", action_l2, "must be >= 0");
  Require(max_u > 0, "max_u", max_u, "must be positive");
  Require(clip_obs > 0, "clip_obs", clip_obs, "must be positive");
  Require(norm_eps > 0, "norm_eps", norm_eps, "must be positive");
  Require(norm_clip > 0, "norm_clip", norm_clip, "must be positive");
  nn.Validate();
}

nn::MlpConfig NetworkShape(const DdpgConfig& config, int input, int output, nn::Activation out) {
  nn::MlpConfig shape{{input}, nn::Activation::kRelu, out};
  for (int l = 0; l < config.hidden_layers; ++l) shape.widths.push_back(config.hidden_units);
  shape.widths.push_back(output);
  return shape;
}

void TargetBounds(const DdpgConfig& config, float* low, float* high) {
  const float clip_return = static_cast<float>(1.0 / (1.0 - config.gamma));
  const float inf = std::numeric_limits<float>::infinity();
  switch (config.target_clip) {
    case TargetClip::kNonpositive:
      *low = -clip_return;
      *high = 0.0f;
      break;
    case TargetClip::kNonnegative:
      *low = 0.0f;
      *high = clip_return;
      break;
    case TargetClip::kNone:
      *low = -inf;
      *high = inf;
      break;
  }
}

void UpdateClipped(const Eigen::Ref<const Eigen::MatrixXf>& raw, float clip,
                   nn::RunningNormalizer& norm, Eigen::Ref<Eigen::MatrixXf> column) {
  for (Eigen::Index j = 0; j < raw.cols(); ++j) {  // column by column: no temporary
    column = raw.col(j).cwiseMax(-clip).cwiseMin(clip);
    norm.Update(column);
  }
  norm.RecomputeStats();
}

Ddpg::Ddpg(const DdpgConfig& config, const DdpgDims& dims, engine::Rng& init_rng)
    : config_(config), dims_(dims) {
  config_.Validate();
  IM3HRL_DEMAND(dims.obs >= 0 && dims.descriptor >= 0 && dims.goal >= 0 && dims.action >= 1 &&
                    dims.actor_input() >= 1,
                "DDPG dims obs " << dims.obs << ", descriptor " << dims.descriptor << ", goal "
                                 << dims.goal << ", action " << dims.action);
  const nn::GemmConfig gemm = config_.nn.Resolve();
  actor_ =
      nn::Mlp(NetworkShape(config_, dims.actor_input(), dims.action, nn::Activation::kTanh), gemm);
  actor_.InitGlorotUniform(init_rng);
  critic_ = nn::Mlp(NetworkShape(config_, dims.critic_input(), 1, nn::Activation::kLinear), gemm);
  critic_.InitGlorotUniform(init_rng);
  target_actor_ = actor_;
  target_critic_ = critic_;
  actor_adam_ = nn::Adam(actor_.num_params(), nn::AdamConfig{config_.actor_lr});
  critic_adam_ = nn::Adam(critic_.num_params(), nn::AdamConfig{config_.critic_lr});
  const nn::NormalizerConfig norm{config_.norm_eps, config_.norm_clip};
  obs_norm_ = nn::RunningNormalizer(dims.obs, norm);
  goal_norm_ = nn::RunningNormalizer(dims.goal, norm);

  TargetBounds(config_, &target_low_, &target_high_);
  reducer_ = engine::ChunkReducer({actor_.num_params(), critic_.num_params()}, 4);
}

void Ddpg::EnsureBatch(int n) {
  if (n <= capacity_) return;
  capacity_ = n;
  input_.resize(dims_.critic_input(), n);
  clipped_.resize(std::max(dims_.obs, dims_.goal), n);
}

void Ddpg::set_threads(int threads) {
  IM3HRL_DEMAND(threads >= 1, "DDPG threads must be >= 1, got " << threads);
  threads_ = engine::UsableThreads(threads);
}

void Ddpg::set_goal_mask(std::vector<std::pair<int, int>> slots) {
  IM3HRL_DEMAND(slots.empty() || static_cast<int>(slots.size()) == dims_.descriptor,
                "goal mask of " << slots.size() << " slots for " << dims_.descriptor << " modules");
  for (const auto& [first, second] : slots) {
    IM3HRL_DEMAND(0 <= first && first <= second && second <= dims_.goal,
                  "goal slot [" << first << ", " << second << ") of " << dims_.goal);
  }
  goal_slots_ = std::move(slots);
}

void Ddpg::MaskGoals(Eigen::Ref<Eigen::MatrixXf> input) const {
  if (goal_slots_.empty()) return;
  const int d0 = dims_.obs, g0 = dims_.obs + dims_.descriptor;
  for (Eigen::Index j = 0; j < input.cols(); ++j) {
    int module = -1;
    for (int m = 0; m < dims_.descriptor && module < 0; ++m) {
      if (input(d0 + m, j) != 0.0f) module = m;
    }
    if (module < 0) continue;
    const auto [first, second] = goal_slots_[module];
    for (int i = 0; i < dims_.goal; ++i) {
      if (i < first || i >= second) input(g0 + i, j) = 0.0f;
    }
  }
}

void Ddpg::FillStateRows(const Eigen::MatrixXf& o, const replay::TransitionColumns& batch,
                         int begin, int n, Eigen::Ref<Eigen::MatrixXf> input,
                         Eigen::Ref<Eigen::MatrixXf> clipped_rows) const {
  const float clip = static_cast<float>(config_.clip_obs);
  auto fill = [&](const Eigen::MatrixXf& raw, const nn::RunningNormalizer& norm, int row,
                  int rows) {
    auto clipped = clipped_rows.topLeftCorner(rows, n);
    clipped = raw.middleCols(begin, n).cwiseMax(-clip).cwiseMin(clip);
    if (config_.normalize) {
      norm.Normalize(clipped, input.middleRows(row, rows));
    } else {
      input.middleRows(row, rows) = clipped;
    }
  };
  fill(o, obs_norm_, 0, dims_.obs);
  input.middleRows(dims_.obs, dims_.descriptor) = batch.descriptor.middleCols(begin, n);
  fill(batch.g, goal_norm_, dims_.obs + dims_.descriptor, dims_.goal);
  MaskGoals(input.topRows(dims_.actor_input()));
}

void Ddpg::RunChunk(ChunkWorkspace& ws, const replay::TransitionColumns& batch, int begin, int n,
                    ChunkSums& sums) const {
  const int state_rows = dims_.actor_input();
  const int a = dims_.action;
  const float gamma = static_cast<float>(config_.gamma);
  const float max_u = static_cast<float>(config_.max_u);
  const float inv_n = 1.0f / static_cast<float>(n);
  const float l2_scale = static_cast<float>(2.0 * config_.action_l2 / (static_cast<double>(n) * a));
  auto in = ws.input.leftCols(n);
  auto next_in = ws.next_input.leftCols(n);
  auto y = ws.target.leftCols(n);
  auto grad_q = ws.grad_q.leftCols(n);
  auto grad_pi = ws.grad_pi.leftCols(n);
  ws.actor.ZeroGradients();
  ws.critic.ZeroGradients();

  // Target y = clip(r + γ·Q′(o′, π′(o′))), with the same g and descriptor for o′.
  FillStateRows(batch.o2, batch, begin, n, next_in, ws.clipped);
  next_in.bottomRows(a) = ws.target_actor.Forward(next_in.topRows(state_rows));  // π′/max_u
  const nn::ConstMatrixMap q_next = ws.target_critic.Forward(next_in);
  y = (batch.r.middleCols(begin, n) + gamma * q_next).cwiseMax(target_low_).cwiseMin(target_high_);
  sums.target = y.cast<double>().sum();

  // Critic: ∂/∂Q of mean (Q − y)² is 2(Q − y)/n.
  FillStateRows(batch.o, batch, begin, n, in, ws.clipped);
  in.bottomRows(a) = batch.u.middleCols(begin, n) / max_u;
  const nn::ConstMatrixMap q = ws.critic.Forward(in);
  grad_q = q - y;
  sums.critic = grad_q.cast<double>().squaredNorm();
  grad_q *= 2.0f * inv_n;
  ws.critic.Backward(grad_q);

  // Actor, through the critic before its step (the reference computes both gradients first).
  const nn::ConstMatrixMap pi = ws.actor.Forward(in.topRows(state_rows));  // tanh output = π/max_u
  in.bottomRows(a) = pi;
  const nn::ConstMatrixMap q_pi = ws.critic.Forward(in);
  sums.q_pi = q_pi.cast<double>().sum();
  sums.l2 = pi.cast<double>().squaredNorm();
  grad_q.setConstant(-inv_n);  // ∂(−mean Q)/∂Q
  grad_pi = ws.critic.InputGradient(grad_q, state_rows, a);
  grad_pi += l2_scale * pi;  // ∂(action_l2·mean (π/max_u)²)/∂(π/max_u)
  ws.actor.Backward(grad_pi);
}

DdpgUpdateStats Ddpg::Update(const replay::TransitionColumns& batch, int workers) {
  const int total = batch.size();
  IM3HRL_DEMAND(workers >= 1 && total >= workers && total % workers == 0,
                "DDPG batch of " << total << " columns for " << workers << " workers");
  IM3HRL_DEMAND(
      batch.o.rows() == dims_.obs && batch.o2.rows() == dims_.obs && batch.g.rows() == dims_.goal &&
          batch.descriptor.rows() == dims_.descriptor && batch.u.rows() == dims_.action &&
          batch.r.rows() == 1 && batch.o.cols() == total && batch.o2.cols() == total &&
          batch.g.cols() == total && batch.descriptor.cols() == total && batch.u.cols() == total,
      "DDPG batch shapes do not match the learner's dims");
  const int n = total / workers;
  const int threads = std::min(threads_, workers);

  // Each thread's networks (given the current parameters where they compute); buffers that fit
  // a chunk.
  while (static_cast<int>(chunk_ws_.size()) < threads) {
    ChunkWorkspace& ws = chunk_ws_.emplace_back();
    ws.actor = actor_;
    ws.critic = critic_;
    ws.target_actor = target_actor_;
    ws.target_critic = target_critic_;
  }
  for (int t = 0; t < threads; ++t) {
    ChunkWorkspace& ws = chunk_ws_[t];
    if (ws.input.cols() < n) {
      ws.input.resize(dims_.critic_input(), n);
      ws.next_input.resize(dims_.critic_input(), n);
      ws.clipped.resize(std::max(dims_.obs, dims_.goal), n);
      ws.target.resize(1, n);
      ws.grad_q.resize(1, n);
      ws.grad_pi.resize(dims_.action, n);
    }
  }
  // Every workspace the chunks may run in takes the current parameters, on the threads.
  engine::ParallelFor(threads, threads, engine::Spread::kStatic, [&](int t, int) {
    ChunkWorkspace& ws = chunk_ws_[t];
    ws.actor.params() = actor_.params();
    ws.critic.params() = critic_.params();
    ws.target_actor.params() = target_actor_.params();
    ws.target_critic.params() = target_critic_.params();
  });
  // The chunks' gradients summed in worker order into the networks' (engine/core/chunk_reducer.h).
  reducer_.Reduce(
      workers, threads, team_,
      [&](int t, int w, double* scalars) {
        ChunkSums sums;
        RunChunk(chunk_ws_[t], batch, w * n, n, sums);
        scalars[0] = sums.critic;
        scalars[1] = sums.q_pi;
        scalars[2] = sums.l2;
        scalars[3] = sums.target;
      },
      [&](int t, int v) {
        return v == 0 ? chunk_ws_[t].actor.grads().data() : chunk_ws_[t].critic.grads().data();
      },
      {actor_.grads().data(), critic_.grads().data()});
  ChunkSums sum{reducer_.chunk_scalar(0, 0), reducer_.chunk_scalar(0, 1),
                reducer_.chunk_scalar(0, 2), reducer_.chunk_scalar(0, 3)};
  for (int w = 1; w < workers; ++w) {
    sum.critic += reducer_.chunk_scalar(w, 0);
    sum.q_pi += reducer_.chunk_scalar(w, 1);
    sum.l2 += reducer_.chunk_scalar(w, 2);
    sum.target += reducer_.chunk_scalar(w, 3);
  }
  critic_adam_.Step(critic_.params(), critic_.grads(), threads);
  actor_adam_.Step(actor_.params(), actor_.grads(), threads);

  const int a = dims_.action;
  DdpgUpdateStats stats;
  stats.critic_loss = sum.critic / total;
  stats.q_mean = sum.q_pi / total;
  stats.actor_loss = -stats.q_mean + config_.action_l2 * sum.l2 / (static_cast<double>(total) * a);
  stats.target_mean = sum.target / total;
  return stats;
}

void Ddpg::UpdateTargets() {
  nn::PolyakUpdate(target_actor_.params(), actor_.params(), config_.polyak);
  nn::PolyakUpdate(target_critic_.params(), critic_.params(), config_.polyak);
}

void Ddpg::Act(const float* obs, const float* descriptor, const float* goal, float* action,
               ActBuffers& buffers) const {
  const float clip = static_cast<float>(config_.clip_obs);
  if (buffers.in.size() < dims_.actor_input()) buffers.in.resize(dims_.actor_input());
  if (buffers.out.size() < dims_.action) buffers.out.resize(dims_.action);
  float* x = buffers.in.data();
  for (int i = 0; i < dims_.obs; ++i) x[i] = std::min(std::max(obs[i], -clip), clip);
  std::copy(descriptor, descriptor + dims_.descriptor, x + dims_.obs);
  float* xg = x + dims_.obs + dims_.descriptor;
  for (int i = 0; i < dims_.goal; ++i) xg[i] = std::min(std::max(goal[i], -clip), clip);
  if (config_.normalize) {
    obs_norm_.NormalizeOne(x, x);
    goal_norm_.NormalizeOne(xg, xg);
  }
  Eigen::Map<Eigen::MatrixXf> column(x, dims_.actor_input(), 1);
  MaskGoals(column);
  actor_.ForwardOne(x, buffers.out.data(), buffers.net);
  const float max_u = static_cast<float>(config_.max_u);
  for (int i = 0; i < dims_.action; ++i) action[i] = max_u * buffers.out[i];
}

nn::MatrixRef Ddpg::ActInput(const nn::ConstMatrixRef& o, const nn::ConstMatrixRef& d,
                             const nn::ConstMatrixRef& g, nn::MatrixRef action,
                             Eigen::MatrixXf& buffer) const {
  const int n = static_cast<int>(o.cols());
  IM3HRL_DEMAND(o.rows() == dims_.obs && d.rows() == dims_.descriptor && g.rows() == dims_.goal &&
                    d.cols() == n && g.cols() == n && action.rows() == dims_.action &&
                    action.cols() == n,
                "ActBatch shapes");
  if (buffer.cols() < n) buffer.resize(dims_.actor_input(), n);
  nn::MatrixRef in = buffer.leftCols(n);
  const float clip = static_cast<float>(config_.clip_obs);
  auto obs_rows = in.topRows(dims_.obs);
  auto goal_rows = in.bottomRows(dims_.goal);
  obs_rows = o.cwiseMax(-clip).cwiseMin(clip);
  goal_rows = g.cwiseMax(-clip).cwiseMin(clip);
  if (config_.normalize) {
    obs_norm_.Normalize(obs_rows, obs_rows);
    goal_norm_.Normalize(goal_rows, goal_rows);
  }
  in.middleRows(dims_.obs, dims_.descriptor) = d;
  MaskGoals(in);
  return in;
}

void Ddpg::ActBatchOn(nn::Mlp& actor, Eigen::MatrixXf& input, const nn::ConstMatrixRef& o,
                      const nn::ConstMatrixRef& d, const nn::ConstMatrixRef& g,
                      nn::MatrixRef action) const {
  const nn::MatrixRef in = ActInput(o, d, g, action, input);
  action = actor.Forward(in) * static_cast<float>(config_.max_u);
}

void Ddpg::ActBatch(const nn::ConstMatrixRef& o, const nn::ConstMatrixRef& d,
                    const nn::ConstMatrixRef& g, bool target, nn::MatrixRef action) {
  const int n = static_cast<int>(o.cols());
  const nn::MatrixRef in = ActInput(o, d, g, action, act_batch_in_);
  nn::Mlp& net = target ? target_actor_ : actor_;
  const float max_u = static_cast<float>(config_.max_u);
  // Whole groups of columns that the GEMM computes alike however the batch is cut.
  const int unit = nn::IndependentColumnBlock(net.gemm_config().backend);
  const int groups = n / unit;
  const int parts =
      batch_acting_ == static_cast<int>(target) ? std::min(1 + act_copies_used_, groups) : 1;
  if (parts <= 1) {
    action = net.Forward(in) * max_u;
    return;
  }
  // Part t: groups [groups·t/parts, groups·(t+1)/parts), the last part to column n.
  auto slice_begin = [&](int t) { return t == parts ? n : groups * t / parts * unit; };
  engine::ParallelFor(parts, parts, engine::Spread::kStatic, [&](int t, int) {
    const int begin = slice_begin(t), count = slice_begin(t + 1) - begin;
    nn::Mlp& part_net = t == 0 ? net : act_copies_[t - 1];
    action.middleCols(begin, count) = part_net.Forward(in.middleCols(begin, count)) * max_u;
  });
}

void Ddpg::BeginBatchActing(bool target) {
  IM3HRL_DEMAND(batch_acting_ < 0, "BeginBatchActing twice");
  nn::Mlp& net = target ? target_actor_ : actor_;
  act_copies_used_ = threads_ - 1;
  try {
    while (static_cast<int>(act_copies_.size()) < act_copies_used_) act_copies_.push_back(net);
    for (int c = 0; c < act_copies_used_; ++c) {
      act_copies_[c].params() = net.params();  // the actor and its target share one shape
      act_copies_[c].FreezeWeights();
    }
    net.FreezeWeights();
  } catch (...) {  // nothing left frozen: a later Begin starts afresh
    for (int c = 0; c < act_copies_used_ && c < static_cast<int>(act_copies_.size()); ++c) {
      act_copies_[c].ThawWeights();
    }
    net.ThawWeights();
    throw;
  }
  batch_acting_ = target ? 1 : 0;
}

void Ddpg::EndBatchActing() {
  if (batch_acting_ < 0) return;
  const bool target = batch_acting_ == 1;
  batch_acting_ = -1;
  for (int c = 0; c < act_copies_used_; ++c) act_copies_[c].ThawWeights();
  (target ? target_actor_ : actor_).ThawWeights();  // throws if its weights changed meanwhile
}

void Ddpg::UpdateNormalizers(const Eigen::Ref<const Eigen::MatrixXf>& o,
                             const Eigen::Ref<const Eigen::MatrixXf>& g) {
  IM3HRL_DEMAND(o.rows() == dims_.obs && g.rows() == dims_.goal, "normaliser update with "
                                                                     << o.rows() << " obs rows and "
                                                                     << g.rows() << " goal rows");
  const float clip = static_cast<float>(config_.clip_obs);
  EnsureBatch(1);
  UpdateClipped(o, clip, obs_norm_, clipped_.topLeftCorner(dims_.obs, 1));
  UpdateClipped(g, clip, goal_norm_, clipped_.topLeftCorner(dims_.goal, 1));
}

nn::ConstMatrixMap Ddpg::EvaluateQ(const replay::TransitionColumns& batch) {
  const int n = batch.size();
  EnsureBatch(n);
  auto in = input_.leftCols(n);
  FillStateRows(batch.o, batch, 0, n, in, clipped_);
  in.bottomRows(dims_.action) = batch.u / static_cast<float>(config_.max_u);
  return critic_.Forward(in);
}

void Ddpg::Archive(engine::StateArchive& a) {
  a.Child("actor", actor_);
  a.Child("critic", critic_);
  a.Child("target_actor", target_actor_);
  a.Child("target_critic", target_critic_);
  a.Child("actor_adam", actor_adam_);
  a.Child("critic_adam", critic_adam_);
  a.Child("obs_norm", obs_norm_);
  a.Child("goal_norm", goal_norm_);
}

}  // namespace im3hrl::algorithms::learners
