// algorithms/agents/im3hrl_agent.h — IM3HRL (paper §III–IV, Algorithm 2) and its ablations.
// Two levels: the high level π_h (learners::GoalProposer) proposes each training episode's goal
// in the selected module's goal space from s_0 (Reading A: one proposal per episode, H = T);
// the low level π_l is the modular UVFA of CURIOUS (learners::Ddpg) pursuing it. Modules are
// chosen by p_CLP (eq. 10) from noise-free self-evaluations; replay splits each minibatch over
// modules by the same (1 − C)|LP| weights and substitutes modules on relabeled rows; a fraction
// x of every minibatch is relabeled by FGRS (agents/fgrs.h) with goals reached inside a 5-member
// Gaussian ensemble trained on the real transitions, the rest by HER "future". Then one DDPG
// step of π_l and one of π_h on the same rows (eq. 15, 17–18). Presets (spec algorithm names):
//   im3hrl      high level + CLP + FGRS
//   im3hrl_her  high level + CLP + HER future (paper Fig. 10)
//   mha         high level + uniform modules and replay + HER future (paper Fig. 6: the
//               hierarchy alone, to compare with M-UVFA; docs/im3hrl.md)
// Evaluation episodes pursue the env's test goals (as CURIOUS evaluates); self-evaluations too,
// unless high_level.self_evaluation_goals = "proposed".
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/agents/ddpg_agent_core.h"
#include "algorithms/agents/fgrs.h"
#include "algorithms/agents/learner_common.h"
#include "algorithms/curriculum/module_selector.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/learners/goal_proposer.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/agent.h"
#include "engine/core/chunk_reducer.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::agents {

enum class ProposerTraining { kPerStep, kPerProposal };
enum class SelfEvaluationGoals { kEnv, kProposed };
enum class Relabeling { kFgrs, kHer };
inline constexpr engine::Choice<ProposerTraining> kProposerTrainingNames[] = {
    {"per_step", ProposerTraining::kPerStep}, {"per_proposal", ProposerTraining::kPerProposal}};
inline constexpr engine::Choice<SelfEvaluationGoals> kSelfEvaluationGoalsNames[] = {
    {"env", SelfEvaluationGoals::kEnv}, {"proposed", SelfEvaluationGoals::kProposed}};
inline constexpr engine::Choice<Relabeling> kRelabelingNames[] = {{"fgrs", Relabeling::kFgrs},
                                                                  {"her", Relabeling::kHer}};

struct HighLevelConfig {
  bool enabled = true;
  // "per_step": trained on the low level's rows of D̂ with r + γ·Q_h′(s′, m_d, g) (eq. 17–18);
  // "per_proposal": one row per proposal (s_0, m_d, g, R_env = the proposal achieved at T).
  ProposerTraining training = ProposerTraining::kPerStep;
  double noise = 0.2;       // Gaussian std on u ∈ [−1, 1] of a training proposal
  double env_goal_p = 0.3;  // a training episode pursues the env's goal instead, with this p
  SelfEvaluationGoals self_evaluation_goals = SelfEvaluationGoals::kEnv;
  int proposal_buffer = 100000;  // per_proposal: proposals kept (FIFO)
  int update_every = 1;          // one π_h step per this many π_l steps
  learners::DdpgConfig ddpg;     // its networks and optimiser

  template <typename V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("training", training, kProposerTrainingNames);
    v("noise", noise);
    v("env_goal_p", env_goal_p);
    v("self_evaluation_goals", self_evaluation_goals, kSelfEvaluationGoalsNames);
    v("proposal_buffer", proposal_buffer);
    v("update_every", update_every);
    v("ddpg", ddpg);
  }
  void Validate() const;
};

struct DynamicsConfig {
  models::GaussianEnsembleConfig ensemble;  // 5 members, PETS/MBPO defaults
  int train_steps = 25;                     // minibatch steps per cycle, members in turn
  int batch_size = 256;
  int warmup_episodes = 200;  // FGRS starts once this many episodes are stored (HER until then)
  int scaler_refit_cycles = 10;
  int scaler_samples = 10000;
  // false: the control "FGRS with an untrained model" — the members keep their initial weights
  // (their input scaler is still fitted on real data, so the rollouts start in range), and FGRS
  // relabels from the same warm-up on with goals that carry no knowledge of the dynamics.
  bool learn = true;

  template <typename V>
  void Visit(V& v) {
    v("ensemble", ensemble);
    v("train_steps", train_steps);
    v("batch_size", batch_size);
    v("warmup_episodes", warmup_episodes);
    v("scaler_refit_cycles", scaler_refit_cycles);
    v("scaler_samples", scaler_samples);
    v("learn", learn);
  }
  void Validate() const;
};

struct Im3hrlConfig {
  Im3hrlConfig() { selector.selection = curriculum::Selection::kClp; }
  curriculum::ModuleSelectorConfig selector;  // selection "clp", ε 0.4, window l
  curriculum::ReplayModules replay_modules = curriculum::ReplayModules::kClp;
  Relabeling relabel = Relabeling::kFgrs;
  replay::ReplayConfig replay;
  LearnerConfig learner;  // the low level: noise, normaliser samples, ddpg.*
  HighLevelConfig high_level;
  FgrsConfig fgrs;
  DynamicsConfig model;
  // true (default): every worker's rows of D̂ are relabeled on their own (FGRS's subset,
  // horizons, members and samples from a stream per worker and update) and the proposer's
  // gradient is summed per worker chunk, as DDPG's: both then share out over --trial-threads and
  // --mpi data ranks. false: one relabel over the whole minibatch and one serial proposer pass,
  // the bits of the 2-core study's IM3HRL results (docs/im3hrl.md, "Worker chunks").
  bool worker_chunks = true;
  // worker_chunks: each worker's rows relabeled in this many groups of consecutive rows, group g
  // of worker w from the stream of index (update·W + w)·G + g (1: the worker's stream itself);
  // a rank's threads take whole groups, so a rank that owns one worker's chunk can use several
  // threads. The bits depend on the groups, never on the threads (docs/im3hrl.md).
  int fgrs_groups = 1;

  template <typename V>
  void Visit(V& v) {
    selector.Visit(v);
    v("replay_modules", replay_modules, curriculum::kReplayModulesNames);
    v("relabel", relabel, kRelabelingNames);
    replay.Visit(v);
    learner.Visit(v);
    v("high_level", high_level);
    v("fgrs", fgrs);
    v("model", model);
    v("worker_chunks", worker_chunks);
    v("fgrs_groups", fgrs_groups);
  }
  void Validate() const;
};

struct Im3hrlHerConfig : Im3hrlConfig {
  Im3hrlHerConfig() { relabel = Relabeling::kHer; }
};

struct MhaConfig : Im3hrlConfig {
  MhaConfig() {
    selector.selection = curriculum::Selection::kRandom;
    replay_modules = curriculum::ReplayModules::kUniform;
    relabel = Relabeling::kHer;
  }
};

class Im3hrlAgent : public engine::Agent {
 public:
  Im3hrlAgent(const Im3hrlConfig& config, const engine::AgentContext& context);

  int SelectModule(engine::Rng& rng) override { return selector_.Sample(rng); }
  // Proposals are pure (a lane's buffers only); Store counts them and keeps their spread.
  bool ChooseGoal(int lane, int module, const float* obs, engine::EpisodeKind kind,
                  engine::Rng& rng, float* goal) override;
  int PrepareLanes(int lanes) override;
  void Act(int lane, const float* obs, int module, const float* goal, engine::ActMode mode,
           engine::Rng& rng, float* action) override;
  void RecordSelfEvaluation(int module, bool success) override {
    selector_.Record(module, success);
  }
  void Store(const engine::Episode& episode) override;
  void EndRolloutCall() override;
  void TrainCycle(std::vector<float>& metrics) override;
  engine::CurriculumState Curriculum() const override { return CurriculumOf(selector_); }
  // Counters, both levels, the ensemble, FGRS's range, replay, selector, the proposal log.
  void ArchiveState(engine::StateArchive& a) override;
  std::vector<std::string> TrainMetricNames() const override {
    return MetricNames(config_, layout_);
  }
  static std::vector<std::string> MetricNames(const Im3hrlConfig& config,
                                              const engine::EnvLayout& layout);

  const replay::ModuleReplay& replay() const { return replay_; }
  learners::Ddpg& ddpg() { return ddpg_; }
  learners::GoalProposer& proposer() { return proposer_; }
  models::GaussianEnsemble& model() { return model_; }
  bool fgrs_active() const;
  // FGRS with goals from the ensemble (not fgrs.goal_source = "noise"): the model is trained.
  bool uses_model() const;
  // The proposals' per-row training data (per_proposal): s_0, module, goal, r_h.
  struct Proposal {
    std::vector<float> obs, goal;
    int module = 0;
    float reward = -1;
  };
  const std::deque<Proposal>& proposals() const { return proposals_; }

  // The horizons at which the model's achieved-goal error is recorded.
  static constexpr int kModelHorizons[] = {1, 5, 10, 20, 30};

 private:
  // The train/ series after UpdateAverages' four, in MetricNames order; then per module the
  // proposal series (count, success, spread), then per horizon × module the model error.
  enum Series {
    kReplayEpisodes,
    kHighCriticLoss,
    kHighQMean,
    kModelNll,
    kModelHoldoutMse,
    kFgrsRows,
    kFgrsPositive,
    kHerPositive,
    kFgrsGoalShift,
    kFgrsSteps,
    kOriginalGoalRows,
    kPositiveRows,
    kScalarSeries
  };
  static constexpr int kLowLevelSeries = 4;  // UpdateAverages::Names()
  int Slot(Series s) const { return kLowLevelSeries + s; }
  int ProposalSlot(int module) const { return kLowLevelSeries + kScalarSeries + 3 * module; }
  int HorizonSlot(int horizon_index, int module) const {
    return kLowLevelSeries + kScalarSeries + 3 * layout_.num_modules() +
           horizon_index * layout_.num_modules() + module;
  }

  void TrainModel(std::vector<float>& metrics);
  void MeasureModelHorizons(std::vector<float>& metrics);
  // What one cycle's updates add up to, for its train/ series.
  struct CycleStats {
    UpdateAverages low;
    double high_critic = 0, high_q = 0;
    int high_updates = 0;
    FgrsStats fgrs;
    // Rows still holding their episode's own goal, and rows with r = 0 (after all relabeling).
    int64_t rows = 0, original_rows = 0, positive_rows = 0;
  };
  void Update(const std::vector<double>& proportions, int u, CycleStats& cycle);
  void RelabelMinibatch(uint64_t index, CycleStats& cycle);  // FGRS over all of D̂ at once
  void RelabelByWorker(uint64_t index, CycleStats& cycle);   // worker_chunks: chunk by chunk
  void CountHerOnly(CycleStats& cycle) const;                // no FGRS: HER's rows alone
  void UpdateProposer(uint64_t index, CycleStats& cycle);
  void WriteCycleMetrics(const CycleStats& cycle, std::vector<float>& metrics) const;
  void WriteProposalMetrics(std::vector<float>& metrics);
  void FillGoalMaps(const replay::TransitionBatch& batch);
  void ArchiveProposals(engine::StateArchive& a);
  void SampleProposals(int n, engine::Rng& rng);

  Im3hrlConfig config_;
  // The config's option strings, resolved once.
  curriculum::ReplayModules replay_modules_;
  Relabeling relabel_;
  ProposerTraining training_;
  SelfEvaluationGoals self_evaluation_goals_;
  const engine::ModularGoalEnv& env_;
  engine::EnvLayout layout_;
  engine::ScheduleConfig schedule_;
  uint64_t seed_;
  DdpgAgentCore core_;  // the low level's streams, behaviour noise and normaliser feed
  learners::Ddpg ddpg_;
  engine::Rng high_level_init_, model_init_;  // their initial weights' streams
  learners::GoalProposer proposer_;
  models::GaussianEnsemble model_;
  Fgrs fgrs_;
  replay::ModuleReplay replay_;
  curriculum::ModuleSelector selector_;
  replay::TransitionBatch batch_, normalizer_batch_;
  // worker_chunks: each chunk's FGRS statistics (FgrsStats' six, then its r = 0 rows), gathered
  // from the ranks that relabeled them.
  static constexpr int kRelabelScalars = 7;
  engine::ChunkReducer relabel_reducer_{{}, kRelabelScalars};
  std::vector<double> group_stats_;  // this rank's groups' scalars, kRelabelScalars each
  // worker_chunks on several threads: one FGRS lane per thread, each with a replica of the
  // ensemble (refreshed once per cycle, after the model trained) and its own actor copy.
  struct RelabelLane {
    models::GaussianEnsemble model;
    Fgrs fgrs;
    RelabelLane(const models::GaussianEnsemble& m, const FgrsConfig& c,
                const engine::ModularGoalEnv& env)
        : model(m), fgrs(c, env, model) {
      model.set_threads(1);
      fgrs.set_own_actor(true);
    }
  };
  std::vector<std::unique_ptr<RelabelLane>> lanes_;
  bool lanes_stale_ = true;
  void PrepareRelabelLanes(int threads);
  learners::ProposerBatch proposer_batch_;
  replay::TransitionColumns proposal_rows_;
  models::TransitionSet model_batch_, scaler_set_, holdout_set_;
  Eigen::MatrixXf horizon_state_, horizon_next_, horizon_action_;
  std::vector<int> horizon_member_;
  std::vector<float> ag_pred_, ag_real_;
  std::deque<Proposal> proposals_;
  struct ProposalLane {  // one lane's proposal u and goal map (ChooseGoal)
    std::vector<float> u, offset, scale;
  };
  std::vector<ProposalLane> proposal_lanes_;
  int metric_count_ = 0;
  // Per-cycle proposal counts and successes per module, and per module a ring of its last
  // kSpreadWindow training proposals (goal_dim floats each) whose std is the recorded spread: a
  // cycle holds too few proposals per module for a meaningful std at small scale.
  static constexpr int kSpreadWindow = 100;
  std::vector<int> proposed_, proposal_successes_;
  std::vector<std::vector<float>> recent_proposals_;
  std::vector<int> recent_count_;
  int64_t stored_ = 0, updates_ = 0, cycles_ = 0;
  bool model_trained_ = false;
};

}  // namespace im3hrl::algorithms::agents
