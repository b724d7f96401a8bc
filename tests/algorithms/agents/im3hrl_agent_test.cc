#include "algorithms/agents/im3hrl_agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"
#include "tests/algorithms/temp_h5_file.h"

namespace im3hrl::algorithms::agents {
namespace {

sim::fixtures::PointMassConfig PointMass() {
  return PointMassTask({"reach", "reach", "distractor"});
}

Im3hrlConfig Small() {
  Im3hrlConfig config;
  config.learner.ddpg.hidden_units = 64;
  config.high_level.ddpg.hidden_units = 64;
  config.model.ensemble.hidden_units = {64, 64};
  config.model.ensemble.weight_decay = {};
  config.model.warmup_episodes = 40;
  config.model.train_steps = 10;
  config.model.scaler_samples = 500;
  config.fgrs.max_horizon = 5;
  return config;
}

class Recorder : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow& row) override { last = row; }
  void OnCurriculum(int64_t, const engine::CurriculumState& state) override { curriculum = state; }
  void OnTrain(int64_t, const std::vector<float>& metrics) override { train.push_back(metrics); }
  engine::EvaluationRow last;
  engine::CurriculumState curriculum;
  std::vector<std::vector<float>> train;
};

// A checkpoint taken with FGRS running (the model trained, proposals logged): an agent built from
// the same config and loaded from it goes on exactly as the saved one, where a fresh one does not.
TEST(Im3hrlAgent, ALoadedCheckpointContinuesBitIdentically) {
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = SmallSchedule(1, 10, 30);
  schedule.updates = 5;
  const Im3hrlConfig config = Small();
  Im3hrlAgent saved(config, {env, schedule, 1});
  for (int64_t call = 0; call < 20; ++call) RunCall(env, saved, schedule, call);
  ASSERT_TRUE(saved.fgrs_active());
  TempFile file;
  SaveTo(engine::h5::CreateGroup(file.get(), "agent").get(), saved);
  file.Reopen();
  Im3hrlAgent loaded(config, {env, schedule, 1}), fresh(config, {env, schedule, 1});
  LoadFrom(engine::h5::OpenGroup(file.get(), "agent").get(), loaded);
  bool fresh_differs = false;
  for (int64_t call = 20; call < 24; ++call) {
    const std::vector<float> want = RunCall(env, saved, schedule, call);
    EXPECT_TRUE(SameBits(RunCall(env, loaded, schedule, call), want)) << "call " << call;
    fresh_differs |= !SameBits(RunCall(env, fresh, schedule, call), want);
    EXPECT_EQ(loaded.Curriculum().probability, saved.Curriculum().probability);
  }
  EXPECT_TRUE(fresh_differs) << "the test cannot tell a loaded agent from a fresh one";
}

// A model that diverges stops the trial with its own message, not a later "DDPG diverged".
TEST(Im3hrlAgent, ADivergedModelStopsTheTrialNamingTheModel) {
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = SmallSchedule(1, 10, 30);
  schedule.updates = 5;
  Im3hrlConfig config = Small();
  config.model.ensemble.learning_rate = 1e30;  // one Adam step puts the weights near 1e30
  Im3hrlAgent agent(config, {env, schedule, 1});
  std::string message;
  try {
    for (int64_t call = 0; call < 40; ++call) RunCall(env, agent, schedule, call);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("dynamics model diverged"), std::string::npos) << message;
}

// FGRS's clip range comes from the normalisers' samples: without samples the option would be
// silently off, so the config says so instead.
TEST(Im3hrlAgent, ClippingToTheObservedRangeNeedsNormaliserSamples) {
  Im3hrlConfig config = Small();
  config.learner.normalizer_samples = 0;
  EXPECT_THROW(config.Validate(), engine::InputError);
  config.fgrs.clip_to_observed = false;
  EXPECT_NO_THROW(config.Validate());
  config.fgrs.clip_to_observed = true;
  config.relabel = Relabeling::kHer;  // no FGRS, nothing to clip
  EXPECT_NO_THROW(config.Validate());
}

TEST(Im3hrlAgent, PresetsDifferOnlyInCurriculumAndRelabeling) {
  const Im3hrlConfig im3hrl;
  const Im3hrlHerConfig her;
  const MhaConfig mha;
  EXPECT_EQ(im3hrl.selector.selection, curriculum::Selection::kClp);
  EXPECT_EQ(im3hrl.replay_modules, curriculum::ReplayModules::kClp);
  EXPECT_EQ(im3hrl.relabel, Relabeling::kFgrs);
  EXPECT_DOUBLE_EQ(im3hrl.selector.epsilon, 0.4);
  EXPECT_DOUBLE_EQ(im3hrl.fgrs.fraction, 0.8);
  EXPECT_EQ(im3hrl.fgrs.max_horizon, 30);
  EXPECT_EQ(im3hrl.model.ensemble.members, 5);
  EXPECT_EQ(her.relabel, Relabeling::kHer);
  EXPECT_EQ(her.selector.selection, curriculum::Selection::kClp);
  EXPECT_EQ(mha.relabel, Relabeling::kHer);
  EXPECT_EQ(mha.selector.selection, curriculum::Selection::kRandom);
  EXPECT_EQ(mha.replay_modules, curriculum::ReplayModules::kUniform);
  for (const Im3hrlConfig* c :
       {&im3hrl, static_cast<const Im3hrlConfig*>(&her), static_cast<const Im3hrlConfig*>(&mha)}) {
    EXPECT_TRUE(c->high_level.enabled);
  }
}

int MetricIndex(const Im3hrlConfig& config, const engine::ModularGoalEnv& env,
                const std::string& name) {
  const std::vector<std::string> names = Im3hrlAgent::MetricNames(config, env.layout());
  const auto found = std::find(names.begin(), names.end(), name);
  EXPECT_NE(found, names.end()) << name;
  return static_cast<int>(found - names.begin());
}

// The mean of a train/ series over the given cycles.
double MeanOf(const std::vector<std::vector<float>>& cycles, int index) {
  double sum = 0;
  for (const std::vector<float>& m : cycles) sum += m[index];
  return sum / static_cast<double>(cycles.size());
}

// The FGRS controls' bookkeeping: the share of rows that keep their episode's goal is
// (1 − x)/(1 + k) with FGRS (x of all rows relabeled, HER's 1 − 1/(1 + k) of the rest) and
// 1/(1 + k) with HER alone, so IM3HRL-HER at k = 24 matches IM3HRL's 0.04 at x = 0.8, k = 4;
// the goal-noise control relabels the same share without a model; positive_rows is r = 0's share.
TEST(Im3hrlAgent, RecordsTheOriginalGoalShareThatTheMatchedControlMatches) {
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = SmallSchedule(1, 10, 30);
  Im3hrlConfig im3hrl = Small();
  Im3hrlConfig her = Small();
  her.relabel = Relabeling::kHer;
  Im3hrlConfig matched = her;
  matched.replay.replay_k = 24;
  Im3hrlConfig noise = Small();
  noise.fgrs.goal_source = GoalSource::kNoise;
  const struct {
    const char* name;
    Im3hrlConfig config;
    double share;
  } cases[] = {{"im3hrl", im3hrl, 0.2 * 0.2},
               {"her", her, 0.2},
               {"matched", matched, 1.0 / 25},
               {"noise", noise, 0.2 * 0.2}};
  for (const auto& c : cases) {
    Im3hrlAgent agent(c.config, {env, schedule, 1});
    std::vector<std::vector<float>> late;
    for (int64_t call = 0; call < 24; ++call) {
      std::vector<float> metrics = RunCall(env, agent, schedule, call);
      if (call >= 18) late.push_back(std::move(metrics));
    }
    const bool fgrs = c.config.relabel == Relabeling::kFgrs;
    EXPECT_EQ(agent.fgrs_active(), fgrs) << c.name;
    // 6 cycles × 20 updates × 256 rows: the share's standard error is below 0.002.
    EXPECT_NEAR(MeanOf(late, MetricIndex(c.config, env, "original_goal_rows")), c.share, 0.01)
        << c.name;
    const double positive = MeanOf(late, MetricIndex(c.config, env, "positive_rows"));
    EXPECT_GT(positive, 0.0) << c.name;
    EXPECT_LT(positive, 1.0) << c.name;
    const double nll = MeanOf(late, MetricIndex(c.config, env, "model_nll"));
    EXPECT_EQ(std::isnan(nll), c.config.relabel == Relabeling::kHer ||
                                   c.config.fgrs.goal_source == GoalSource::kNoise)
        << c.name << ": only FGRS with the model trains one";
  }
}

// model.learn = false (the control "FGRS with an untrained model"): FGRS relabels from the same
// warm-up on, but the members keep the weights they were initialised with.
TEST(Im3hrlAgent, TheUntrainedModelControlRelabelsWithTheInitialWeights) {
  sim::fixtures::PointMassEnv env(PointMass());
  engine::ScheduleConfig schedule = SmallSchedule(1, 10, 30);
  schedule.updates = 5;
  Im3hrlConfig frozen = Small();
  frozen.model.learn = false;
  Im3hrlAgent untrained(frozen, {env, schedule, 1}), trained(Small(), {env, schedule, 1});
  const Eigen::VectorXf initial = untrained.model().member(0).params();
  ASSERT_TRUE(initial == trained.model().member(0).params());
  double relabeled = 0;
  for (int64_t call = 0; call < 20; ++call) {
    relabeled += RunCall(env, untrained, schedule, call)[MetricIndex(frozen, env, "fgrs_rows")];
    RunCall(env, trained, schedule, call);
  }
  EXPECT_TRUE(untrained.fgrs_active());
  EXPECT_GT(relabeled, 0.0);
  for (int m = 0; m < untrained.model().members(); ++m) {
    Im3hrlAgent fresh(frozen, {env, schedule, 1});
    EXPECT_TRUE(untrained.model().member(m).params() == fresh.model().member(m).params()) << m;
  }
  EXPECT_FALSE(trained.model().member(0).params() == initial) << "the trained model did not learn";
  // The control needs no training steps: with none it still relabels.
  frozen.model.train_steps = 0;
  Im3hrlAgent no_steps(frozen, {env, schedule, 1});
  for (int64_t call = 0; call < 20; ++call) RunCall(env, no_steps, schedule, call);
  EXPECT_TRUE(no_steps.fgrs_active());
}

// Reading A: a training proposal lies in the module's goal range (offset ± scale of the env's
// goal map); test evaluations and (by default) self-evaluations pursue the env's goal.
TEST(Im3hrlAgent, ProposalsStayInTheModulesGoalRange) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = SmallSchedule(1, 1, 3);
  Im3hrlConfig config = Small();
  config.high_level.env_goal_p = 0.0;
  config.high_level.noise = 5.0;  // far beyond the range before clipping
  Im3hrlAgent agent(config, {env, schedule, 1});
  std::vector<float> obs(env.layout().obs_dim, 0.3f);
  float offset[2], scale[2];
  env.GoalMap(0, obs.data(), offset, scale);
  engine::Rng rng(1, "choose");
  int at_bound = 0;
  for (int i = 0; i < 200; ++i) {
    float goal[2] = {9, 9};
    ASSERT_TRUE(agent.ChooseGoal(0, i % 3, obs.data(), engine::EpisodeKind::kTraining, rng, goal));
    for (int d = 0; d < 2; ++d) {
      EXPECT_GE(goal[d], offset[d] - scale[d] - 1e-6f);
      EXPECT_LE(goal[d], offset[d] + scale[d] + 1e-6f);
      at_bound += std::abs(std::abs(goal[d]) - scale[d]) < 1e-6f ? 1 : 0;
    }
  }
  EXPECT_GT(at_bound, 100);  // the clip to [−1, 1] was exercised
  float goal[2] = {0.25f, -0.25f};
  EXPECT_FALSE(agent.ChooseGoal(0, 0, obs.data(), engine::EpisodeKind::kTestEvaluation, rng, goal));
  EXPECT_FALSE(agent.ChooseGoal(0, 0, obs.data(), engine::EpisodeKind::kSelfEvaluation, rng, goal));
  EXPECT_EQ(goal[0], 0.25f);
}

// The high level's reward for one proposal (per_proposal training) is the success of that
// proposal at T: the episode is scored on the proposed goal, which differs from the env's.
TEST(Im3hrlAgent, StoresTheProposalsSuccessAtT) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = SmallSchedule(1, 1, 3);
  Im3hrlConfig config = Small();
  config.high_level.env_goal_p = 0.0;
  config.high_level.training = ProposerTraining::kPerProposal;
  Im3hrlAgent agent(config, {env, schedule, 1});
  const engine::EnvLayout& layout = env.layout();
  for (int i = 0; i < 40; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, agent, i % 2, engine::ActMode::kExplore, 2, "train", i, i, episode,
                       engine::EpisodeKind::kTraining);
    ASSERT_TRUE(episode.goal_chosen);
    const int slot = layout.goal_offset(episode.module);
    const float* last_goal = episode.goal.data() + (layout.episode_steps - 1) * layout.goal_dim();
    const float* ag_T = episode.ag.data() + layout.episode_steps * layout.ag_dim;
    const bool success = env.Reward(episode.module, ag_T, last_goal + slot) == 0.0f;
    EXPECT_EQ(episode.success, success);
    EXPECT_NE(episode.env_goal[0], last_goal[slot]);  // the proposal, not the env's goal
    agent.Store(episode);
    ASSERT_EQ(agent.proposals().size(), static_cast<size_t>(i + 1));
    EXPECT_EQ(agent.proposals().back().reward, success ? 0.0f : -1.0f);
    EXPECT_EQ(agent.proposals().back().goal[slot], episode.goal[slot]);
  }
}

// End to end on the point mass: IM3HRL (high level, CLP, FGRS after its warm-up) learns both
// reach modules, FGRS really relabels, and its model learns (the NLL and one-step error fall).
TEST(Im3hrlAgent, LearnsToReachOnThePointMassWithFgrs) {
  sim::fixtures::PointMassEnv env(PointMass());
  const engine::ScheduleConfig schedule = SmallSchedule(15, 10, 30);
  Im3hrlAgent agent(Small(), {env, schedule, 3});
  Recorder recorder;
  engine::RunTrial(env, agent, schedule, 3, recorder);
  EXPECT_GE(recorder.last.success[0], 0.8);
  EXPECT_GE(recorder.last.success[1], 0.8);
  EXPECT_EQ(recorder.last.success[2], 0.0);
  EXPECT_TRUE(agent.fgrs_active());
  const std::vector<std::string> names = Im3hrlAgent::MetricNames(Small(), env.layout());
  auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << "no train/ series " << name;
    return it == names.end() ? 0 : static_cast<int>(it - names.begin());
  };
  const std::vector<float>& last = recorder.train.back();
  ASSERT_EQ(last.size(), names.size());
  // Worker chunks (the default): round(x · 128) of each of the 2 workers' 128 rows.
  EXPECT_NEAR(last[column("fgrs_rows")], 2 * std::lround(0.8 * 128) / 256.0, 1e-6);
  EXPECT_GT(last[column("fgrs_steps")], 1.0);
  EXPECT_TRUE(std::isfinite(last[column("model_holdout_mse")]));
  EXPECT_TRUE(std::isfinite(last[column("high_critic_loss")]));
  EXPECT_TRUE(std::isfinite(last[column("model_ag_error_h5_reach1")]));
  const std::vector<float>& early = recorder.train[5];
  EXPECT_LT(last[column("model_nll")], early[column("model_nll")]);
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
