#include "algorithms/models/gaussian_ensemble.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"

namespace im3hrl::algorithms::models {
namespace {

// Forward passes outside training run in column chunks of at most this many samples, so
// prediction on a large set does not grow every member's workspace to the set's size.
constexpr int kChunk = 256;

// out = softplus(x) = max(x, 0) + log1p(exp(−|x|)): no overflow for large |x|. out may be x.
void Softplus(const nn::ConstMatrixRef& x, nn::MatrixRef out) {
  out.array() = x.array().max(0.0f) + (-x.array().abs()).exp().log1p();
}

nn::MatrixMap Cols(Eigen::MatrixXf& buffer, int rows, int cols) {
  return nn::MatrixMap(buffer.data(), rows, cols);
}

}  // namespace

void GaussianEnsembleConfig::Validate() const {
  using engine::Require;
  Require(members >= 1, "members", members, "must be at least 1");
  Require(!hidden_units.empty(), "hidden_units", hidden_units.size(), "needs at least one layer");
  for (int units : hidden_units) Require(units >= 1, "hidden_units", units, "must be positive");
  Require(learning_rate > 0, "learning_rate", learning_rate, "must be positive");
  Require(weight_decay.empty() || weight_decay.size() == hidden_units.size() + 1, "weight_decay",
          weight_decay.size(), "needs one coefficient per weight layer (hidden layers + output)");
  for (double decay : weight_decay) Require(decay >= 0, "weight_decay", decay, "must be >= 0");
  Require(max_logvar_init > min_logvar_init, "max_logvar_init", max_logvar_init,
          "must exceed min_logvar_init");
  Require(logvar_bound_penalty >= 0, "logvar_bound_penalty", logvar_bound_penalty, "must be >= 0");
  nn.Validate();
}

GaussianEnsemble::GaussianEnsemble(const GaussianEnsembleConfig& config, int state_dim,
                                   int action_dim, engine::Rng& init_rng)
    : config_(config), state_dim_(state_dim), action_dim_(action_dim) {
  config_.Validate();
  IM3HRL_DEMAND(state_dim >= 1 && action_dim >= 0,
                "ensemble dims: state " << state_dim << ", action " << action_dim);
  nn::MlpConfig shape;
  shape.widths.push_back(state_dim + action_dim);
  for (int units : config_.hidden_units) shape.widths.push_back(units);
  shape.widths.push_back(2 * state_dim);
  shape.hidden = config_.activation;
  shape.output = nn::Activation::kLinear;
  const nn::GemmConfig gemm = config_.nn.Resolve();
  const nn::AdamConfig adam{config_.learning_rate};
  for (int m = 0; m < config_.members; ++m) {
    members_.emplace_back(shape, gemm);
    if (config_.init == MemberInit::kTruncatedNormal) {
      members_.back().InitTruncatedNormal(init_rng);
    } else {
      members_.back().InitGlorotUniform(init_rng);
    }
    adams_.emplace_back(members_.back().num_params(), adam);
  }
  bounds_.resize(2 * state_dim);
  bounds_.head(state_dim).setConstant(static_cast<float>(config_.max_logvar_init));
  bounds_.tail(state_dim).setConstant(static_cast<float>(config_.min_logvar_init));
  bound_grads_ = Eigen::VectorXf::Zero(2 * state_dim);
  bounds_adam_ = nn::Adam(2 * state_dim, adam);
  input_mean_ = Eigen::VectorXf::Zero(state_dim + action_dim);
  input_std_ = Eigen::VectorXf::Ones(state_dim + action_dim);
  ws_.bootstrap.resize(config_.members);
  ws_.train_scratch.resize(config_.members);
  ws_.member_nll.resize(config_.members);
}

void GaussianEnsemble::EnsureBatch(int n) {
  if (n <= ws_.capacity) return;
  ws_.capacity = n;
  const int s = state_dim_;
  ws_.input.resize(s + action_dim_, n);
  ws_.target.resize(s, n);
  ws_.u2.resize(s, n);
  ws_.mean_buf.resize(s, n);
  ws_.logvar_buf.resize(s, n);
  // A member may be asked for any number of columns up to n (PredictNextState splits a chunk by
  // member): its workspace is sized for all of them at once, so steady state allocates nothing.
  for (nn::Mlp& member : members_) member.Reserve(n);
  const int chunk = std::min(n, kChunk);
  ws_.scratch.resize(members_.size());
  for (MemberScratch& w : ws_.scratch) {
    w.input.resize(s + action_dim_, chunk);
    w.u.resize(s, chunk);
    w.lv.resize(s, chunk);
    w.state.resize(s, chunk);
    w.action.resize(action_dim_, chunk);
    w.mean.resize(s, chunk);
    w.logvar.resize(s, chunk);
    w.columns.reserve(chunk);
  }
}

void GaussianEnsemble::Reserve(int columns) {
  EnsureBatch(std::min(columns, kChunk));
  if (ws_.all_noise.cols() < columns) ws_.all_noise.resize(state_dim_, columns);
}

void GaussianEnsemble::set_threads(int threads) {
  IM3HRL_DEMAND(threads >= 1, "ensemble threads must be >= 1, got " << threads);
  threads_ = engine::UsableThreads(threads);
}

void GaussianEnsemble::FitInputScaler(const nn::ConstMatrixRef& state,
                                      const nn::ConstMatrixRef& action) {
  IM3HRL_DEMAND(state.rows() == state_dim_ && action.rows() == action_dim_ &&
                    state.cols() == action.cols() && state.cols() >= 1,
                "scaler data: state " << state.rows() << "x" << state.cols() << ", action "
                                      << action.rows() << "x" << action.cols());
  const double n = static_cast<double>(state.cols());
  for (int i = 0; i < state_dim_ + action_dim_; ++i) {
    auto row = [&](Eigen::Index j) -> double {
      return i < state_dim_ ? state(i, j) : action(i - state_dim_, j);
    };
    double sum = 0;
    for (Eigen::Index j = 0; j < state.cols(); ++j) sum += row(j);
    const double mean = sum / n;
    double squares = 0;
    for (Eigen::Index j = 0; j < state.cols(); ++j) squares += (row(j) - mean) * (row(j) - mean);
    const double stddev = std::sqrt(squares / n);  // numpy std: population (ddof = 0)
    input_mean_[i] = static_cast<float>(mean);
    input_std_[i] = stddev < 1e-12 ? 1.0f : static_cast<float>(stddev);
  }
}

void GaussianEnsemble::Normalize(const nn::ConstMatrixRef& state, const nn::ConstMatrixRef& action,
                                 nn::MatrixRef input) const {
  const int s = state_dim_;
  for (Eigen::Index j = 0; j < state.cols(); ++j) {
    input.col(j).head(s).array() =
        (state.col(j).array() - input_mean_.head(s).array()) / input_std_.head(s).array();
    input.col(j).tail(action_dim_).array() =
        (action.col(j).array() - input_mean_.tail(action_dim_).array()) /
        input_std_.tail(action_dim_).array();
  }
}

void GaussianEnsemble::ZeroGradients() {
  for (nn::Mlp& net : members_) net.ZeroGradients();
  bound_grads_.setZero();
}

void GaussianEnsemble::AddBoundPenaltyGradient() {
  const float penalty = static_cast<float>(config_.logvar_bound_penalty);
  bound_grads_.head(state_dim_).array() += penalty;
  bound_grads_.tail(state_dim_).array() -= penalty;
}

void GaussianEnsemble::EnsureTrainBatch(TrainScratch& w, int n) {
  if (n <= w.capacity) return;
  w.capacity = n;
  const int s = state_dim_;
  w.input.resize(s + action_dim_, n);
  w.raw_state.resize(s, n);
  w.raw_action.resize(action_dim_, n);
  w.target.resize(s, n);
  w.grad_out.resize(2 * s, n);
  w.u1.resize(s, n);
  w.u2.resize(s, n);
  w.lv.resize(s, n);
  w.bound_grads.resize(2 * s);
}

double GaussianEnsemble::AccumulateGradients(int member, const nn::ConstMatrixRef& input,
                                             const nn::ConstMatrixRef& target) {
  TrainScratch& w = ws_.train_scratch[member];
  const double nll = MemberGradients(w, member, input, target);
  bound_grads_ += w.bound_grads;
  return nll;
}

double GaussianEnsemble::MemberGradients(TrainScratch& w, int member,
                                         const nn::ConstMatrixRef& input,
                                         const nn::ConstMatrixRef& target) {
  const int s = state_dim_;
  const int n = static_cast<int>(input.cols());
  IM3HRL_DEMAND(target.rows() == s && target.cols() == n, "ensemble target shape");
  EnsureTrainBatch(w, n);
  nn::Mlp& net = members_[member];
  const nn::ConstMatrixMap out = net.Forward(input);
  const auto mean = out.topRows(s);
  const auto raw = out.bottomRows(s);
  const auto max_lv = bounds_.head(s);
  const auto min_lv = bounds_.tail(s);
  nn::MatrixMap u1 = Cols(w.u1, s, n);
  nn::MatrixMap u2 = Cols(w.u2, s, n);
  nn::MatrixMap lv = Cols(w.lv, s, n);
  nn::MatrixMap grad = Cols(w.grad_out, 2 * s, n);
  auto d_mean = grad.topRows(s);
  auto d_raw = grad.bottomRows(s);

  // Soft bounds: lv1 = maxlv − softplus(maxlv − raw); lv = minlv + softplus(lv1 − minlv).
  u1 = (-raw).colwise() + max_lv;
  Softplus(u1, lv);
  lv = (-lv).colwise() + max_lv;
  u2 = lv.colwise() - min_lv;
  Softplus(u2, lv);
  lv.colwise() += min_lv;

  // NLL terms; d_mean holds the error and d_raw exp(−lv) until the gradients replace them.
  d_mean = mean - target;
  d_raw.array() = (-lv.array()).exp();
  const double nll_sum =
      (d_mean.array().square() * d_raw.array() + lv.array()).cast<double>().sum();
  const float inv_n = 1.0f / static_cast<float>(Eigen::Index{s} * n);
  // ∂L/∂lv = (1 − e²·exp(−lv))/N, ∂L/∂μ = 2e·exp(−lv)/N.
  d_raw.array() = (1.0f - d_mean.array().square() * d_raw.array()) * inv_n;
  d_mean.array() = 2.0f * d_mean.array() * (-lv.array()).exp() * inv_n;
  // Chain through the bounds: softplus′ = sigmoid. This member's term only: the caller adds the
  // members' terms in member order (the same additions as accumulating them one by one).
  u1.array() = u1.array().logistic();
  u2.array() = u2.array().logistic();
  w.bound_grads.tail(s) = (d_raw.array() * (1.0f - u2.array())).matrix().rowwise().sum();
  d_raw.array() *= u2.array();
  w.bound_grads.head(s) = (d_raw.array() * (1.0f - u1.array())).matrix().rowwise().sum();
  d_raw.array() *= u1.array();
  net.Backward(grad);

  if (!config_.weight_decay.empty()) {
    for (int l = 0; l < net.num_layers(); ++l) {
      net.weight_grad(l) += static_cast<float>(config_.weight_decay[l]) * net.weight(l);
    }
  }
  return nll_sum / (static_cast<double>(s) * n);
}

void GaussianEnsemble::StepAll(const std::vector<bool>& stepped) {
  engine::ParallelFor(std::min(threads_, members()), members(), engine::Spread::kDynamic,
                      [&](int m, int) {
                        if (stepped[m]) adams_[m].Step(members_[m].params(), members_[m].grads());
                      });
  bounds_adam_.Step(bounds_, bound_grads_);
}

double GaussianEnsemble::TrainStep(int member, const nn::ConstMatrixRef& state,
                                   const nn::ConstMatrixRef& action,
                                   const nn::ConstMatrixRef& next_state) {
  IM3HRL_DEMAND(member >= 0 && member < members(), "no ensemble member " << member);
  const int n = static_cast<int>(state.cols());
  TrainScratch& w = ws_.train_scratch[member];
  EnsureTrainBatch(w, n);
  nn::MatrixMap input = Cols(w.input, state_dim_ + action_dim_, n);
  nn::MatrixMap target = Cols(w.target, state_dim_, n);
  Normalize(state, action, input);
  target = next_state - state;
  members_[member].ZeroGradients();
  bound_grads_.setZero();
  const double nll = AccumulateGradients(member, input, target);
  AddBoundPenaltyGradient();
  adams_[member].Step(members_[member].params(), members_[member].grads());
  bounds_adam_.Step(bounds_, bound_grads_);
  return nll;
}

void GaussianEnsemble::Gather(TrainScratch& w, const TransitionSet& data,
                              const std::vector<int>& index, int begin, int count) {
  EnsureTrainBatch(w, count);
  nn::MatrixMap state = Cols(w.raw_state, state_dim_, count);
  nn::MatrixMap action = Cols(w.raw_action, action_dim_, count);
  nn::MatrixMap target = Cols(w.target, state_dim_, count);
  for (int k = 0; k < count; ++k) {
    const int j = index[begin + k];
    state.col(k) = data.state.col(j);
    action.col(k) = data.action.col(j);
    target.col(k) = data.next_state.col(j) - data.state.col(j);
  }
  Normalize(state, action, Cols(w.input, state_dim_ + action_dim_, count));
}

double GaussianEnsemble::Train(const TransitionSet& data, const EnsembleTrainOptions& options,
                               engine::Rng& rng) {
  const int n = data.size();
  IM3HRL_DEMAND(n >= 1 && options.batch_size >= 1 && options.epochs >= 0,
                "ensemble training on " << n << " samples, batch " << options.batch_size);
  IM3HRL_DEMAND(data.action.cols() == n && data.next_state.cols() == n,
                "transition set columns differ");
  FitInputScaler(data.state, data.action);
  for (std::vector<int>& index : ws_.bootstrap) {  // PETS: randint(N, size=[members, N])
    index.resize(n);
    for (int& i : index) i = static_cast<int>(rng.UniformInt(n));
  }
  const int batches = (n + options.batch_size - 1) / options.batch_size;
  std::vector<bool> stepped(members(), true);
  int steps = 0;
  double last_epoch_nll = 0;
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    for (std::vector<int>& index : ws_.bootstrap) {  // Fisher–Yates reshuffle of each member's rows
      for (int i = n - 1; i > 0; --i) std::swap(index[i], index[rng.UniformInt(i + 1)]);
    }
    double epoch_nll = 0;
    int epoch_batches = 0;
    for (int b = 0; b < batches; ++b) {
      if (options.max_batches > 0 && steps >= options.max_batches) break;
      const int begin = b * options.batch_size;
      const int count = std::min(options.batch_size, n - begin);
      ZeroGradients();
      // Members at once (each its own network and buffers), then their NLLs and bound terms
      // summed in member order, as one thread adds them.
      engine::ParallelFor(
          std::min(threads_, members()), members(), engine::Spread::kDynamic, [&](int m, int) {
            TrainScratch& w = ws_.train_scratch[m];
            Gather(w, data, ws_.bootstrap[m], begin, count);
            ws_.member_nll[m] =
                MemberGradients(w, m, Cols(w.input, state_dim_ + action_dim_, count),
                                Cols(w.target, state_dim_, count));
          });
      for (int m = 0; m < members(); ++m) {
        epoch_nll += ws_.member_nll[m];
        bound_grads_ += ws_.train_scratch[m].bound_grads;
      }
      AddBoundPenaltyGradient();
      StepAll(stepped);
      ++steps;
      ++epoch_batches;
    }
    if (epoch_batches > 0) last_epoch_nll = epoch_nll / (epoch_batches * members());
  }
  return last_epoch_nll;
}

void GaussianEnsemble::PredictDelta(int member, const nn::ConstMatrixRef& state,
                                    const nn::ConstMatrixRef& action, nn::MatrixRef mean,
                                    nn::MatrixRef logvar) {
  IM3HRL_DEMAND(member >= 0 && member < members(), "PredictDelta of member " << member);
  EnsureBatch(std::min(static_cast<int>(state.cols()), kChunk));
  PredictDeltaWith(ws_.scratch[member], member, state, action, mean, logvar);  // checks the shapes
}

void GaussianEnsemble::PredictDeltaWith(MemberScratch& w, int member,
                                        const nn::ConstMatrixRef& state,
                                        const nn::ConstMatrixRef& action, nn::MatrixRef mean,
                                        nn::MatrixRef logvar) {
  const int s = state_dim_;
  const int n = static_cast<int>(state.cols());
  IM3HRL_DEMAND(action.cols() == n && mean.cols() == n && logvar.cols() == n && mean.rows() == s &&
                    logvar.rows() == s,
                "PredictDelta shapes");
  for (int begin = 0; begin < n; begin += kChunk) {
    const int count = std::min(kChunk, n - begin);
    nn::MatrixMap input = Cols(w.input, s + action_dim_, count);
    Normalize(state.middleCols(begin, count), action.middleCols(begin, count), input);
    const nn::ConstMatrixMap out = members_[member].Forward(input);
    nn::MatrixMap u = Cols(w.u, s, count);
    nn::MatrixMap lv = Cols(w.lv, s, count);
    u = (-out.bottomRows(s)).colwise() + bounds_.head(s);
    Softplus(u, lv);
    lv = (-lv).colwise() + bounds_.head(s);
    u = lv.colwise() - bounds_.tail(s);
    Softplus(u, lv);
    lv.colwise() += bounds_.tail(s);
    mean.middleCols(begin, count) = out.topRows(s);
    logvar.middleCols(begin, count) = lv;
  }
}

// Member `member`'s columns of the chunk [begin, begin + count): gathered, predicted, written to
// their own columns of next_state (no other member touches them). ws_.all_noise holds every ε.
void GaussianEnsemble::PredictMemberColumns(int member, int begin, int count,
                                            const std::vector<int>& member_of_column,
                                            const nn::ConstMatrixRef& state,
                                            const nn::ConstMatrixRef& action, PredictMode mode,
                                            nn::MatrixRef next_state) {
  const int s = state_dim_;
  MemberScratch& w = ws_.scratch[member];
  w.columns.clear();
  for (int j = begin; j < begin + count; ++j) {
    if (member_of_column[j] == member) w.columns.push_back(j);
  }
  if (w.columns.empty()) return;
  const int k = static_cast<int>(w.columns.size());
  nn::MatrixMap gathered_state = Cols(w.state, s, k);
  nn::MatrixMap gathered_action = Cols(w.action, action_dim_, k);
  for (int c = 0; c < k; ++c) {
    gathered_state.col(c) = state.col(w.columns[c]);
    gathered_action.col(c) = action.col(w.columns[c]);
  }
  nn::MatrixMap mean = Cols(w.mean, s, k);
  nn::MatrixMap logvar = Cols(w.logvar, s, k);
  PredictDeltaWith(w, member, gathered_state, gathered_action, mean, logvar);
  for (int c = 0; c < k; ++c) {
    const int j = w.columns[c];
    next_state.col(j) = state.col(j) + mean.col(c);
    if (mode == PredictMode::kSample) {
      next_state.col(j).array() +=
          (0.5f * logvar.col(c).array()).exp() * ws_.all_noise.col(j).array();
    }
  }
}

void GaussianEnsemble::PredictNextState(const std::vector<int>& member_of_column,
                                        const nn::ConstMatrixRef& state,
                                        const nn::ConstMatrixRef& action, PredictMode mode,
                                        engine::Rng* rng, nn::MatrixRef next_state) {
  const int s = state_dim_;
  const int n = static_cast<int>(state.cols());
  IM3HRL_DEMAND(static_cast<int>(member_of_column.size()) == n && action.cols() == n &&
                    next_state.rows() == s && next_state.cols() == n,
                "PredictNextState shapes");
  IM3HRL_DEMAND(mode == PredictMode::kMean || rng != nullptr, "sampling needs an rng");
  for (int j = 0; j < n; ++j) {
    IM3HRL_DEMAND(member_of_column[j] >= 0 && member_of_column[j] < members(),
                  "no ensemble member " << member_of_column[j]);
  }
  EnsureBatch(std::min(n, kChunk));
  // Every ε first: the same draws, in the same order, as chunk by chunk (chunks are consecutive
  // column ranges of a column-major matrix), so each member can then run all its chunks.
  if (mode == PredictMode::kSample) {
    if (ws_.all_noise.cols() < n) ws_.all_noise.resize(s, n);
    rng->FillNormal(ws_.all_noise.data(), static_cast<size_t>(s) * n);
  }
  // Member by member, each in chunk order: the batches each member's network sees are those of
  // a chunk-by-chunk loop (rollouts sort their columns by member, so most chunks hold one).
  auto run = [&](int m) {
    for (int begin = 0; begin < n; begin += kChunk) {
      PredictMemberColumns(m, begin, std::min(kChunk, n - begin), member_of_column, state, action,
                           mode, next_state);
    }
  };
  const int threads = std::min(threads_, members());
  engine::ParallelFor(threads, members(), engine::Spread::kDynamic, [&](int m, int) { run(m); });
}

void GaussianEnsemble::MemberDisagreement(const nn::ConstMatrixRef& state,
                                          const nn::ConstMatrixRef& action, nn::MatrixRef out) {
  const int s = state_dim_;
  const int n = static_cast<int>(state.cols());
  IM3HRL_DEMAND(state.rows() == s && action.rows() == action_dim_ && action.cols() == n &&
                    out.rows() == 1 && out.cols() == n,
                "MemberDisagreement shapes");
  EnsureBatch(std::min(n, kChunk));  // before the maps below: PredictDelta must not regrow them
  if (ws_.spread_mean.cols() < std::min(n, kChunk)) {
    ws_.spread_mean.resize(s, kChunk);
    ws_.spread_m2.resize(s, kChunk);
  }
  for (int begin = 0; begin < n; begin += kChunk) {
    const int count = std::min(kChunk, n - begin);
    nn::MatrixMap delta = Cols(ws_.mean_buf, s, count);
    nn::MatrixMap logvar = Cols(ws_.logvar_buf, s, count);
    nn::MatrixMap mean = Cols(ws_.spread_mean, s, count);
    nn::MatrixMap m2 = Cols(ws_.spread_m2, s, count);
    nn::MatrixMap step = Cols(ws_.u2, s, count);  // not used by PredictDelta
    for (int m = 0; m < members(); ++m) {
      PredictDelta(m, state.middleCols(begin, count), action.middleCols(begin, count), delta,
                   logvar);
      if (m == 0) {
        mean = delta;
        m2.setZero();
        continue;
      }
      // Welford: no cancellation when the spread is far below the deltas' magnitude.
      step = delta - mean;
      mean += step / static_cast<float>(m + 1);
      m2.array() += step.array() * (delta - mean).array();
    }
    m2 = (m2 / static_cast<float>(members())).cwiseSqrt();
    out.middleCols(begin, count) = m2.colwise().sum() / static_cast<float>(s);
  }
}

double GaussianEnsemble::HoldoutMse(int member, const TransitionSet& data) {
  const int s = state_dim_;
  const int n = data.size();
  IM3HRL_DEMAND(n >= 1, "holdout set is empty");
  EnsureBatch(std::min(n, kChunk));
  double squared = 0;
  for (int begin = 0; begin < n; begin += kChunk) {
    const int count = std::min(kChunk, n - begin);
    nn::MatrixMap input = Cols(ws_.input, s + action_dim_, count);
    Normalize(data.state.middleCols(begin, count), data.action.middleCols(begin, count), input);
    const nn::ConstMatrixMap out = members_[member].Forward(input);
    nn::MatrixMap error = Cols(ws_.target, s, count);
    error = out.topRows(s) -
            (data.next_state.middleCols(begin, count) - data.state.middleCols(begin, count));
    squared += error.array().square().cast<double>().sum();
  }
  return squared / (static_cast<double>(s) * n);
}

void GaussianEnsemble::Archive(engine::StateArchive& a) {
  const std::string shape = "saved ensemble has a different shape";
  a.Expect("members", static_cast<int64_t>(members()), shape);
  a.Expect("state_dim", static_cast<int64_t>(state_dim_), shape);
  a.Expect("action_dim", static_cast<int64_t>(action_dim_), shape);
  for (int m = 0; m < members(); ++m) {
    std::unique_ptr<engine::StateArchive> member = a.OpenChild("member_" + std::to_string(m));
    member->Child("mlp", members_[m]);
    member->Child("adam", adams_[m]);
  }
  a.Array("logvar_bounds", bounds_);
  a.Child("logvar_bounds_adam", bounds_adam_);
  a.Array("input_mean", input_mean_);
  a.Array("input_std", input_std_);
}

void GaussianEnsemble::CopyParametersFrom(const GaussianEnsemble& other) {
  IM3HRL_DEMAND(other.members() == members() && other.state_dim_ == state_dim_ &&
                    other.action_dim_ == action_dim_,
                "ensemble replica of another shape");
  for (int m = 0; m < members(); ++m) members_[m].params() = other.members_[m].params();
  bounds_ = other.bounds_;
  input_mean_ = other.input_mean_;
  input_std_ = other.input_std_;
}

void GaussianEnsemble::FreezeWeights() {
  for (nn::Mlp& member : members_) member.FreezeWeights();
}

void GaussianEnsemble::ThawWeights() {
  for (nn::Mlp& member : members_) member.ThawWeights();
}

}  // namespace im3hrl::algorithms::models
