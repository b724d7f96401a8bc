#include "algorithms/agents/im3hrl_agent.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "engine/core/check.h"
#include "engine/core/choice.h"
#include "engine/core/parallel_for.h"

namespace im3hrl::algorithms::agents {
namespace {

using engine::Require;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

float MeanOrNaN(double sum, int64_t count) {
  return count > 0 ? static_cast<float>(sum / static_cast<double>(count)) : kNaN;
}

}  // namespace

void HighLevelConfig::Validate() const {
  Require(std::isfinite(noise) && noise >= 0, "noise", noise, "must be >= 0");
  Require(env_goal_p >= 0 && env_goal_p <= 1, "env_goal_p", env_goal_p, "must be in [0, 1]");
  Require(proposal_buffer >= 1 && proposal_buffer <= 10000000, "proposal_buffer", proposal_buffer,
          "must be in [1, 10 000 000]");
  Require(update_every >= 1, "update_every", update_every, "must be at least 1");
  ddpg.Validate();
}

void DynamicsConfig::Validate() const {
  ensemble.Validate();
  Require(train_steps >= 0, "train_steps", train_steps, "must be >= 0");
  Require(batch_size >= 1 && batch_size <= 1000000, "batch_size", batch_size,
          "must be in [1, 1 000 000]");
  Require(warmup_episodes >= 0, "warmup_episodes", warmup_episodes, "must be >= 0");
  Require(scaler_refit_cycles >= 1, "scaler_refit_cycles", scaler_refit_cycles,
          "must be at least 1");
  Require(scaler_samples >= 1 && scaler_samples <= 10000000, "scaler_samples", scaler_samples,
          "must be in [1, 10 000 000]");
}

void Im3hrlConfig::Validate() const {
  selector.Validate();
  replay.Validate();
  learner.Validate();
  high_level.Validate();
  fgrs.Validate();
  model.Validate();
  // FGRS's clip range is the range of the observations the normalisers are fed: with none,
  // clipping would be silently off.
  Require(fgrs_groups >= 1 && fgrs_groups <= 256, "fgrs_groups", fgrs_groups,
          "must be in [1, 256]");
  Require(fgrs_groups == 1 || worker_chunks, "fgrs_groups", fgrs_groups,
          "must be 1 unless worker_chunks = true (the groups split each worker's chunk)");
  if (relabel == Relabeling::kFgrs && fgrs.clip_to_observed) {
    Require(learner.normalizer_samples > 0, "normalizer_samples", learner.normalizer_samples,
            "must be > 0 with fgrs.clip_to_observed = true (its range is taken from "
            "those samples); set fgrs.clip_to_observed = false to run without clipping");
  }
}

std::vector<std::string> Im3hrlAgent::MetricNames(const Im3hrlConfig& /*config*/,
                                                  const engine::EnvLayout& layout) {
  std::vector<std::string> names = UpdateAverages::Names();
  for (const char* name :
       {"replay_episodes", "high_critic_loss", "high_q_mean", "model_nll", "model_holdout_mse",
        "fgrs_rows", "fgrs_positive", "her_positive", "fgrs_goal_shift", "fgrs_steps",
        "original_goal_rows", "positive_rows"}) {
    names.push_back(name);
  }
  for (const engine::ModuleInfo& m : layout.modules) {
    names.push_back("proposals_" + m.name);
    names.push_back("proposal_success_" + m.name);
    names.push_back("proposal_spread_" + m.name);
  }
  for (int h : kModelHorizons) {
    for (const engine::ModuleInfo& m : layout.modules) {
      names.push_back("model_ag_error_h" + std::to_string(h) + "_" + m.name);
    }
  }
  return names;
}

Im3hrlAgent::Im3hrlAgent(const Im3hrlConfig& config, const engine::AgentContext& context)
    : config_(config),
      replay_modules_(config.replay_modules),
      relabel_(config.relabel),
      training_(config.high_level.training),
      self_evaluation_goals_(config.high_level.self_evaluation_goals),
      env_(context.env),
      layout_(context.env.layout()),
      schedule_(context.schedule),
      seed_(context.seed),
      core_(config.learner, context),
      ddpg_(core_.NewLearner(learners::DdpgDims{layout_.obs_dim, layout_.num_modules(),
                                                layout_.goal_dim(), layout_.action_dim})),
      high_level_init_(context.seed, "agent.init_high_level"),
      model_init_(context.seed, "agent.init_model"),
      proposer_(config.high_level.ddpg,
                learners::DdpgDims{layout_.obs_dim, layout_.num_modules(), layout_.goal_dim(), 0},
                high_level_init_),
      model_(config.model.ensemble, layout_.obs_dim, layout_.action_dim, model_init_),
      fgrs_(config.fgrs, context.env, model_),
      replay_(context.env, config.replay, context.schedule.workers,
              context.schedule.episodes_per_cycle()),
      selector_(config.selector, layout_.num_modules()) {
  config_.Validate();
  model_.set_threads(context.threads);  // FGRS's rollouts: the members' forwards at once
  if (config_.worker_chunks) {
    proposer_.set_worker_chunks(true);
    proposer_.set_threads(context.threads);
    proposer_.set_team(context.team);
  }
  PrepareLanes(1);
  metric_count_ = static_cast<int>(MetricNames(config_, layout_).size());
  IM3HRL_DEMAND(static_cast<int>(UpdateAverages::Names().size()) == kLowLevelSeries &&
                    metric_count_ ==
                        HorizonSlot(std::size(kModelHorizons) - 1, layout_.num_modules() - 1) + 1,
                "the train/ slots do not match MetricNames");
  if (config_.high_level.enabled) {
    std::vector<float> obs(layout_.obs_dim, 0.0f), offset(layout_.goal_dim()),
        scale(layout_.goal_dim());
    if (!env_.GoalMap(0, obs.data(), offset.data(), scale.data())) {
      throw engine::InputError(
          "the IM3HRL high level proposes goals through the env's goal map, which this env "
          "does not provide (set high_level.enabled = false)");
    }
  }
  const int n = layout_.num_modules();
  proposed_.assign(n, 0);
  proposal_successes_.assign(n, 0);
  recent_proposals_.resize(n);
  recent_count_.assign(n, 0);
  for (int m = 0; m < n; ++m) {
    recent_proposals_[m].assign(size_t{kSpreadWindow} * layout_.modules[m].goal_dim, 0.0f);
  }
}

bool Im3hrlAgent::uses_model() const {
  return relabel_ == Relabeling::kFgrs && config_.fgrs.goal_source == GoalSource::kModel;
}

bool Im3hrlAgent::fgrs_active() const {
  return relabel_ == Relabeling::kFgrs && (model_trained_ || !uses_model()) &&
         stored_ >= config_.model.warmup_episodes;
}

int Im3hrlAgent::PrepareLanes(int lanes) {
  const int n = core_.PrepareLanes(lanes);
  const size_t G = static_cast<size_t>(layout_.goal_dim());
  proposal_lanes_.resize(
      n, ProposalLane{std::vector<float>(G), std::vector<float>(G), std::vector<float>(G)});
  return n;
}

bool Im3hrlAgent::ChooseGoal(int lane, int module, const float* obs, engine::EpisodeKind kind,
                             engine::Rng& rng, float* goal) {
  const HighLevelConfig& high = config_.high_level;
  if (!high.enabled || kind == engine::EpisodeKind::kTestEvaluation) return false;
  if (kind == engine::EpisodeKind::kSelfEvaluation &&
      self_evaluation_goals_ == SelfEvaluationGoals::kEnv) {
    return false;
  }
  const bool explore = kind == engine::EpisodeKind::kTraining;
  if (explore && rng.Bernoulli(high.env_goal_p)) return false;
  ProposalLane& buffers = proposal_lanes_[lane];
  proposer_.Act(obs, core_.Descriptor(module), buffers.u.data(), core_.lane_buffers(lane));
  const int offset = layout_.goal_offset(module);
  const engine::ModuleInfo& info = layout_.modules[module];
  env_.GoalMap(module, obs, buffers.offset.data(), buffers.scale.data());
  for (int d = 0; d < info.goal_dim; ++d) {
    float u = buffers.u[offset + d];
    if (explore) u += static_cast<float>(high.noise * rng.Normal());
    u = std::min(1.0f, std::max(-1.0f, u));
    goal[d] = buffers.offset[d] + buffers.scale[d] * u;
  }
  return true;
}

void Im3hrlAgent::Act(int lane, const float* obs, int module, const float* goal,
                      engine::ActMode mode, engine::Rng& rng, float* action) {
  core_.ActWithNoise(ddpg_, lane, obs, core_.Descriptor(module), goal, mode, rng, action);
}

void Im3hrlAgent::Store(const engine::Episode& episode) {
  engine::Rng rng = core_.NextStoreStream();
  replay_.Store(episode, rng);
  ++stored_;
  if (!episode.goal_chosen || episode.self_evaluation) return;
  // A training proposal (a stored episode, in slot order): counted, and kept for its spread.
  const int goal_dim = layout_.modules[episode.module].goal_dim;
  IM3HRL_DEMAND(static_cast<int>(episode.chosen_goal.size()) == goal_dim,
                "a chosen goal of " << episode.chosen_goal.size() << " values for module "
                                    << episode.module << " (goal_dim " << goal_dim << ")");
  ++proposed_[episode.module];
  float* kept = recent_proposals_[episode.module].data() +
                size_t(recent_count_[episode.module]++ % kSpreadWindow) * goal_dim;
  std::copy(episode.chosen_goal.begin(), episode.chosen_goal.end(), kept);
  // Reading A: r_h is the success of the proposal at T (the episode was scored on it).
  proposal_successes_[episode.module] += episode.success ? 1 : 0;
  if (training_ != ProposerTraining::kPerProposal) return;
  Proposal p;
  p.obs.assign(episode.obs.begin(), episode.obs.begin() + layout_.obs_dim);
  p.goal.assign(episode.goal.begin(), episode.goal.begin() + layout_.goal_dim());
  p.module = episode.module;
  p.reward = episode.success ? 0.0f : -1.0f;
  proposals_.push_back(std::move(p));
  if (static_cast<int>(proposals_.size()) > config_.high_level.proposal_buffer) {
    proposals_.pop_front();
  }
}

void Im3hrlAgent::EndRolloutCall() {
  selector_.Update();
  engine::Rng rng = core_.NextNormalizerStream();
  if (!replay_.has_new()) return;
  const int count = config_.learner.normalizer_samples * schedule_.workers;
  if (count > 0) {
    replay_.SampleNew(count, rng, normalizer_batch_);
    ddpg_.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
    proposer_.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
    fgrs_.Observe(normalizer_batch_.data.o);
  }
  // The new episodes stay marked until TrainCycle has measured the model on them (held out).
}

void Im3hrlAgent::FillGoalMaps(const replay::TransitionBatch& batch) {
  const int n = batch.size(), G = layout_.goal_dim();
  proposer_batch_.rows = &batch.data;
  proposer_batch_.offset.setZero(G, n);
  proposer_batch_.scale.setZero(G, n);
  for (int j = 0; j < n; ++j) {
    const int m = batch.module[j];
    const int offset = layout_.goal_offset(m);
    env_.GoalMap(m, batch.data.o.col(j).data(), proposer_batch_.offset.col(j).data() + offset,
                 proposer_batch_.scale.col(j).data() + offset);
  }
}

void Im3hrlAgent::SampleProposals(int n, engine::Rng& rng) {
  const int G = layout_.goal_dim();
  proposal_rows_.Resize(layout_.obs_dim, G, layout_.num_modules(), 0, n);
  proposer_batch_.offset.setZero(G, n);
  proposer_batch_.scale.setZero(G, n);
  proposal_rows_.descriptor.setZero();
  for (int j = 0; j < n; ++j) {
    const Proposal& p = proposals_[rng.UniformInt(proposals_.size())];
    proposal_rows_.o.col(j) = Eigen::Map<const Eigen::VectorXf>(p.obs.data(), layout_.obs_dim);
    proposal_rows_.o2.col(j) = proposal_rows_.o.col(j);
    proposal_rows_.g.col(j) = Eigen::Map<const Eigen::VectorXf>(p.goal.data(), G);
    proposal_rows_.descriptor(p.module, j) = 1.0f;
    proposal_rows_.r(0, j) = p.reward;
    const int offset = layout_.goal_offset(p.module);
    env_.GoalMap(p.module, p.obs.data(), proposer_batch_.offset.col(j).data() + offset,
                 proposer_batch_.scale.col(j).data() + offset);
  }
  proposer_batch_.rows = &proposal_rows_;
}

// Algorithm 2's training step, once per rollout call: the model learns from the real
// transitions (measured first on the new episodes it has not seen), then `updates` times a
// minibatch D̂ is drawn by CLP from the module buffers, relabeled (FGRS, or HER alone), and both
// levels take one step on it; the targets move once per cycle.
void Im3hrlAgent::TrainCycle(std::vector<float>& metrics) {
  metrics.assign(metric_count_, kNaN);
  if (uses_model()) {
    MeasureModelHorizons(metrics);  // on the new episodes, before the model trains on them
    TrainModel(metrics);
  }
  replay_.ClearNew();
  lanes_stale_ = true;  // the model and FGRS's range may have changed
  CycleStats cycle;
  const std::vector<double> proportions = replay_.Proportions(
      curriculum::ReplayWeights(selector_, replay_modules_), config_.selector.epsilon);
  if (std::any_of(proportions.begin(), proportions.end(), [](double p) { return p > 0; })) {
    for (int u = 0; u < schedule_.updates; ++u) Update(proportions, u, cycle);
    ddpg_.UpdateTargets();  // once per cycle, as the reference
    if (config_.high_level.enabled) proposer_.UpdateTargets();
  }
  ++cycles_;
  WriteCycleMetrics(cycle, metrics);
  WriteProposalMetrics(metrics);
}

// One update: D̂ = a CLP-mixed minibatch relabeled by FGRS (Algorithm 1) or HER alone, a π_l step
// on it and, every update_every, a π_h step on the same rows (or on the proposal log).
void Im3hrlAgent::Update(const std::vector<double>& proportions, int u, CycleStats& cycle) {
  const uint64_t index = static_cast<uint64_t>(updates_++);
  engine::Rng rng = core_.NextReplayStream();
  replay_.Sample(proportions, schedule_.workers * schedule_.batch_size, rng, batch_);
  if (!fgrs_active()) {
    CountHerOnly(cycle);
  } else if (config_.worker_chunks) {
    RelabelByWorker(index, cycle);
  } else {
    RelabelMinibatch(index, cycle);
  }
  cycle.rows += batch_.size();
  cycle.low.Add(ddpg_.Update(batch_.data, schedule_.workers));
  if (config_.high_level.enabled && u % config_.high_level.update_every == 0) {
    UpdateProposer(index, cycle);
  }
}

void Im3hrlAgent::RelabelMinibatch(uint64_t index, CycleStats& cycle) {
  engine::Rng fgrs_rng(seed_, "agent.fgrs", index);
  const FgrsStats s = fgrs_.Relabel(batch_, replay_.store(), ddpg_, fgrs_rng);
  cycle.fgrs += s;
  cycle.original_rows += batch_.size() - s.relabeled - s.her_rows;
  for (int j = 0; j < batch_.size(); ++j) cycle.positive_rows += batch_.data.r(0, j) == 0.0f;
}

// Chunk w (worker w's rows) on the rank that owns it (ChunkReducer: this rank's block), in
// fgrs_groups groups of consecutive rows, group g from stream "agent.fgrs_worker" with index
// (update·W + w)·G + g (G = 1: update·W + w). The groups run on this rank's threads, lane t's
// replica and actor copy on thread t (one thread: the main FGRS, whose members and actor spread
// over the threads); each chunk's statistics are then summed in group order and only they
// travel. DDPG and the proposer read each chunk on the same rank.
void Im3hrlAgent::RelabelByWorker(uint64_t index, CycleStats& cycle) {
  const int workers = schedule_.workers, n = schedule_.batch_size;
  const int groups = config_.fgrs_groups;
  engine::Team* team = ddpg_.team();
  const auto [first, last] = team != nullptr && team->size() > 1 ? team->MyBlock(workers)
                                                                 : std::pair<int, int>{0, workers};
  const int units = (last - first) * groups;
  const int threads = std::max(1, std::min(ddpg_.threads(), units));
  if (threads > 1) PrepareRelabelLanes(threads);
  group_stats_.assign(static_cast<size_t>(units) * kRelabelScalars, 0.0);
  engine::ParallelFor(threads, units, engine::Spread::kDynamic, [&](int u, int t) {
    const int w = first + u / groups, g = u % groups;
    const uint64_t stream = (index * static_cast<uint64_t>(workers) + w) * groups + g;
    engine::Rng rng(seed_, "agent.fgrs_worker", stream);
    const int begin = w * n + g * n / groups, count = w * n + (g + 1) * n / groups - begin;
    if (count == 0) return;  // more groups than rows: this one is empty (its scalars stay 0)
    Fgrs& fgrs = threads > 1 ? lanes_[t]->fgrs : fgrs_;
    const FgrsStats f = fgrs.Relabel(batch_, begin, count, replay_.store(), ddpg_, rng);
    int positive = 0;
    for (int j = begin; j < begin + count; ++j) positive += batch_.data.r(0, j) == 0.0f;
    double* s = &group_stats_[static_cast<size_t>(u) * kRelabelScalars];
    s[0] = f.relabeled;
    s[1] = f.fgrs_positive;
    s[2] = f.her_rows;
    s[3] = f.her_positive;
    s[4] = f.goal_shift_sum;
    s[5] = static_cast<double>(f.imagined_steps);
    s[6] = positive;
  });
  relabel_reducer_.Reduce(
      workers, 1, team,
      [&](int, int w, double* s) {
        std::fill(s, s + kRelabelScalars, 0.0);
        for (int g = 0; g < groups; ++g) {
          const double* unit =
              &group_stats_[static_cast<size_t>((w - first) * groups + g) * kRelabelScalars];
          for (int k = 0; k < kRelabelScalars; ++k) s[k] += unit[k];
        }
      },
      [](int, int) -> const float* { return nullptr; }, {});
  for (int w = 0; w < workers; ++w) {
    auto chunk = [&](int k) { return relabel_reducer_.chunk_scalar(w, k); };
    FgrsStats f;
    f.relabeled = static_cast<int>(chunk(0));
    f.fgrs_positive = static_cast<int>(chunk(1));
    f.her_rows = static_cast<int>(chunk(2));
    f.her_positive = static_cast<int>(chunk(3));
    f.goal_shift_sum = chunk(4);
    f.imagined_steps = static_cast<int64_t>(chunk(5));
    cycle.fgrs += f;
    cycle.original_rows += n - f.relabeled - f.her_rows;
    cycle.positive_rows += static_cast<int64_t>(chunk(6));
  }
}

void Im3hrlAgent::PrepareRelabelLanes(int threads) {
  while (static_cast<int>(lanes_.size()) < threads) {  // a new lane copies the model as it is
    lanes_.push_back(std::make_unique<RelabelLane>(model_, config_.fgrs, env_));
  }
  if (lanes_stale_) {
    for (auto& lane : lanes_) lane->model.CopyParametersFrom(model_);
    lanes_stale_ = false;
  }
  for (auto& lane : lanes_) lane->fgrs.CopyRangeFrom(fgrs_);
}

void Im3hrlAgent::CountHerOnly(CycleStats& cycle) const {
  FgrsStats her;
  for (int j = 0; j < batch_.size(); ++j) {
    const bool positive = batch_.data.r(0, j) == 0.0f;
    cycle.positive_rows += positive;
    if (batch_.future_step[j] < 0) continue;
    ++her.her_rows;
    her.her_positive += positive ? 1 : 0;
  }
  cycle.fgrs += her;
  cycle.original_rows += batch_.size() - her.her_rows;
}

void Im3hrlAgent::UpdateProposer(uint64_t index, CycleStats& cycle) {
  const bool per_step = training_ == ProposerTraining::kPerStep;
  if (per_step) {
    FillGoalMaps(batch_);
  } else if (!proposals_.empty()) {
    engine::Rng proposal_rng(seed_, "agent.proposals", index);
    SampleProposals(schedule_.workers * schedule_.batch_size, proposal_rng);
  }
  if (!per_step && proposals_.empty()) return;
  const learners::ProposerStats s = proposer_.Update(proposer_batch_, schedule_.workers, per_step);
  if (!std::isfinite(s.critic_loss)) {
    throw std::runtime_error("high-level DDPG diverged: critic loss " +
                             std::to_string(s.critic_loss));
  }
  cycle.high_critic += s.critic_loss;
  cycle.high_q += s.q_mean;
  ++cycle.high_updates;
}

void Im3hrlAgent::WriteCycleMetrics(const CycleStats& cycle, std::vector<float>& metrics) const {
  const std::vector<float> low = cycle.low.Means();
  std::copy(low.begin(), low.end(), metrics.begin());
  const FgrsStats& fgrs = cycle.fgrs;
  metrics[Slot(kReplayEpisodes)] = static_cast<float>(replay_.store().live_episodes());
  metrics[Slot(kHighCriticLoss)] = MeanOrNaN(cycle.high_critic, cycle.high_updates);
  metrics[Slot(kHighQMean)] = MeanOrNaN(cycle.high_q, cycle.high_updates);
  metrics[Slot(kFgrsRows)] =
      cycle.rows > 0 ? static_cast<float>(double(fgrs.relabeled) / double(cycle.rows)) : kNaN;
  metrics[Slot(kFgrsPositive)] = MeanOrNaN(fgrs.fgrs_positive, fgrs.relabeled);
  metrics[Slot(kHerPositive)] = MeanOrNaN(fgrs.her_positive, fgrs.her_rows);
  metrics[Slot(kFgrsGoalShift)] = MeanOrNaN(fgrs.goal_shift_sum, fgrs.relabeled);
  metrics[Slot(kFgrsSteps)] = MeanOrNaN(static_cast<double>(fgrs.imagined_steps), fgrs.relabeled);
  metrics[Slot(kOriginalGoalRows)] =
      MeanOrNaN(static_cast<double>(cycle.original_rows), cycle.rows);
  metrics[Slot(kPositiveRows)] = MeanOrNaN(static_cast<double>(cycle.positive_rows), cycle.rows);
}

// Per module: this cycle's proposals and their success, and the spread (std, averaged over the
// goal dims) of its last kSpreadWindow training proposals; the cycle's counts then restart.
void Im3hrlAgent::WriteProposalMetrics(std::vector<float>& metrics) {
  for (int m = 0; m < layout_.num_modules(); ++m) {
    int i = ProposalSlot(m);
    const int count = proposed_[m];
    metrics[i++] = static_cast<float>(count);
    metrics[i++] = MeanOrNaN(proposal_successes_[m], count);
    const int dims = layout_.modules[m].goal_dim;
    const int kept = std::min(recent_count_[m], kSpreadWindow);
    double spread = 0;
    for (int d = 0; d < dims; ++d) {
      double sum = 0, sumsq = 0;
      for (int k = 0; k < kept; ++k) {
        const double g = recent_proposals_[m][size_t(k) * dims + d];
        sum += g;
        sumsq += g * g;
      }
      const double mean = kept ? sum / kept : 0.0;
      spread += std::sqrt(std::max(0.0, kept ? sumsq / kept - mean * mean : 0.0));
    }
    metrics[i++] = kept >= 2 ? static_cast<float>(spread / dims) : kNaN;
    proposed_[m] = proposal_successes_[m] = 0;
  }
}

void Im3hrlAgent::ArchiveState(engine::StateArchive& a) {
  core_.ArchiveCounters(a);
  a.Value("im3hrl_stored", stored_);
  a.Value("im3hrl_updates", updates_);
  a.Value("im3hrl_cycles", cycles_);
  a.Value("model_trained", model_trained_);
  a.Child("ddpg", ddpg_);
  a.Child("proposer", proposer_);
  a.Child("model", model_);
  a.Child("fgrs", fgrs_);
  a.Child("replay", replay_);
  a.Child("selector", selector_);
  std::unique_ptr<engine::StateArchive> log = a.OpenChild("proposals");
  ArchiveProposals(*log);
}

// The proposal log (per_proposal training rows) and the per-module proposal counters.
void Im3hrlAgent::ArchiveProposals(engine::StateArchive& a) {
  std::vector<float> obs, goal, reward;
  std::vector<int> module;
  for (const Proposal& p : proposals_) {
    obs.insert(obs.end(), p.obs.begin(), p.obs.end());
    goal.insert(goal.end(), p.goal.begin(), p.goal.end());
    module.push_back(p.module);
    reward.push_back(p.reward);
  }
  int64_t count = static_cast<int64_t>(proposals_.size());
  a.Value("count", count);
  a.List("obs", obs);
  a.List("goal", goal);
  a.List("module", module, a.loading() ? count : -1);
  a.List("reward", reward);
  const int64_t n = static_cast<int64_t>(proposed_.size());
  a.List("proposed", proposed_, n);
  a.List("successes", proposal_successes_, n);
  a.List("recent_count", recent_count_, n);
  for (size_t m = 0; m < recent_proposals_.size(); ++m) {
    std::vector<float> recent = recent_proposals_[m];
    a.List("recent_" + std::to_string(m), recent);
    if (recent.size() != recent_proposals_[m].size()) {
      throw engine::InputError("saved recent proposals of module " + std::to_string(m) +
                               " have the wrong size");
    }
    recent_proposals_[m] = std::move(recent);
  }
  if (!a.loading()) return;
  if (std::any_of(recent_count_.begin(), recent_count_.end(), [](int c) { return c < 0; })) {
    throw engine::InputError("saved recent proposal counts are negative");
  }
  const size_t rows = static_cast<size_t>(count);
  const size_t obs_width = static_cast<size_t>(layout_.obs_dim);
  const size_t goal_width = static_cast<size_t>(layout_.goal_dim());
  if (count < 0 || reward.size() != rows || obs.size() != rows * obs_width ||
      goal.size() != rows * goal_width || std::any_of(module.begin(), module.end(), [&](int m) {
        return m < 0 || m >= layout_.num_modules();
      })) {
    throw engine::InputError("saved proposal log is malformed");
  }
  proposals_.clear();
  for (size_t i = 0; i < rows; ++i) {
    Proposal p;
    p.obs.assign(obs.begin() + i * obs_width, obs.begin() + (i + 1) * obs_width);
    p.goal.assign(goal.begin() + i * goal_width, goal.begin() + (i + 1) * goal_width);
    p.module = module[i];
    p.reward = reward[i];
    proposals_.push_back(std::move(p));
  }
}

}  // namespace im3hrl::algorithms::agents
