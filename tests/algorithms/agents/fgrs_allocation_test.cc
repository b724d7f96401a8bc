// FGRS relabeling and the high level's update allocate nothing once warmed up (their own
// binary: allocation_counter.h replaces malloc).
#include <gtest/gtest.h>

#include "algorithms/agents/fgrs.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/goal_proposer.h"
#include "algorithms/models/gaussian_ensemble.h"
#include "algorithms/replay/module_replay.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/allocation_counter.h"

namespace im3hrl::algorithms::agents {
namespace {

using allocation_counter::CountAllocations;

TEST(FgrsAllocationTest, RelabelAndHighLevelUpdateAllocateNothingInSteadyState) {
  sim::fixtures::PointMassConfig env_config;
  env_config.modules = {"reach", "reach", "distractor"};
  env_config.episode_steps = 20;
  sim::fixtures::PointMassEnv env(env_config);
  const engine::EnvLayout& layout = env.layout();
  RandomAgent random(RandomAgentConfig{}, layout);
  replay::ModuleReplay replay(env, replay::ReplayConfig{}, 2, 32);
  engine::Rng store_rng(1, "store");
  for (int i = 0; i < 32; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 3, engine::ActMode::kExplore, 1, "test", i, i, episode);
    replay.Store(episode, store_rng);
  }
  engine::Rng init(2, "init");
  learners::DdpgConfig small;
  small.hidden_units = 32;
  learners::Ddpg ddpg(
      small, {layout.obs_dim, layout.num_modules(), layout.goal_dim(), layout.action_dim}, init);
  learners::GoalProposer proposer(
      small, {layout.obs_dim, layout.num_modules(), layout.goal_dim(), 0}, init);
  models::GaussianEnsembleConfig model_config;
  model_config.hidden_units = {32, 32};
  model_config.weight_decay = {};
  models::GaussianEnsemble model(model_config, layout.obs_dim, layout.action_dim, init);
  Fgrs fgrs(FgrsConfig{}, env, model);

  replay::TransitionBatch batch;
  learners::ProposerBatch proposer_batch{&batch.data, Eigen::MatrixXf::Zero(layout.goal_dim(), 256),
                                         Eigen::MatrixXf::Ones(layout.goal_dim(), 256)};
  const std::vector<double> proportions = {0.4, 0.4, 0.2};
  auto step = [&](uint64_t i) {
    engine::Rng sample_rng(3, "sample", i), fgrs_rng(3, "fgrs", i);
    replay.Sample(proportions, 256, sample_rng, batch);
    fgrs.Observe(batch.data.o);
    const long relabel =
        CountAllocations([&] { fgrs.Relabel(batch, replay.store(), ddpg, fgrs_rng); });
    const long update = CountAllocations([&] {
      ddpg.Update(batch.data, 2);
      proposer.Update(proposer_batch, 2, true);
    });
    return std::make_pair(relabel, update);
  };
  for (uint64_t i = 0; i < 3; ++i) step(i);  // warm-up: workspaces grow to their sizes
  for (uint64_t i = 3; i < 8; ++i) {
    const auto [relabel, update] = step(i);
    EXPECT_EQ(relabel, 0) << "FGRS relabel, update " << i;
    EXPECT_EQ(update, 0) << "DDPG and goal-proposer updates, update " << i;
  }
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
