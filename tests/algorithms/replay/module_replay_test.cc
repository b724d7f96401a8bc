#include "algorithms/replay/module_replay.h"

#include <gtest/gtest.h>

#include <numeric>

#include "algorithms/agents/random_agent.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"

namespace im3hrl::algorithms::replay {
namespace {

class ModuleReplayTest : public ::testing::Test {
 protected:
  ModuleReplayTest() : env_(Config()), agent_(agents::RandomAgentConfig{}, env_.layout()) {}

  static sim::fixtures::PointMassConfig Config() {
    sim::fixtures::PointMassConfig config;
    config.modules = {"reach", "reach", "distractor", "distractor"};
    config.episode_steps = 10;
    return config;
  }

  engine::Episode MakeEpisode(int module, int index) {
    engine::Episode episode;
    engine::RunEpisode(env_, agent_, module, engine::ActMode::kExplore, 1, "test", index, index,
                       episode);
    return episode;
  }

  sim::fixtures::PointMassEnv env_;
  agents::RandomAgent agent_;
};

TEST_F(ModuleReplayTest, DistractorModulesShareOneBuffer) {
  ModuleReplay replay(env_, ReplayConfig{}, 1, 4);
  EXPECT_EQ(replay.num_buffers(), 3);
  EXPECT_EQ(replay.buffer_of(2), replay.buffer_of(3));
  ReplayConfig separate;
  separate.share_distractor_buffers = false;
  EXPECT_EQ(ModuleReplay(env_, separate, 1, 4).num_buffers(), 4);
}

TEST_F(ModuleReplayTest, StoresOnlyWhereTheOutcomeChanged) {
  ModuleReplay replay(env_, ReplayConfig{}, 1, 4);
  engine::Rng rng(1, "store");
  engine::Episode moving = MakeEpisode(0, 0);
  EXPECT_EQ(replay.Store(moving, rng),
            3);  // both reach modules see the point move; distractors walk
  engine::Episode still = moving;
  // A point that ends where it started changes nothing for the reach modules.
  const int obs_dim = env_.layout().obs_dim, ag_dim = env_.layout().ag_dim;
  for (int t = 1; t <= 10; ++t) {
    for (int d = 0; d < 2; ++d) still.obs[t * obs_dim + d] = still.obs[d];
    env_.AchievedGoal(still.obs.data() + t * obs_dim, still.ag.data() + t * ag_dim);
  }
  EXPECT_EQ(replay.Store(still, rng), 1);  // the distractor buffer only
  EXPECT_EQ(replay.buffer_size(replay.buffer_of(0)), 1);
  EXPECT_EQ(replay.buffer_size(replay.buffer_of(2)), 2);
  EXPECT_EQ(replay.store().live_episodes(), 2);
}

TEST_F(ModuleReplayTest, FullBuffersReplaceEntriesAndFreeUnreferencedEpisodes) {
  ReplayConfig config;
  config.buffer_transitions = 50;  // 5 episodes of 10 steps per buffer
  ModuleReplay replay(env_, config, 1, 4);
  engine::Rng rng(1, "store");
  for (int i = 0; i < 200; ++i) {
    replay.Store(MakeEpisode(i % 4, i), rng);
    if (i % 4 == 3) replay.ClearNew();  // the end of a rollout call of 4 episodes
  }
  for (int b = 0; b < replay.num_buffers(); ++b) EXPECT_EQ(replay.buffer_size(b), 5);
  EXPECT_LE(replay.store().live_episodes(), 15);
  EXPECT_GE(replay.store().live_episodes(), 5);
}

TEST_F(ModuleReplayTest, PerWorkerScopeMultipliesTheCapacity) {
  ReplayConfig config;
  config.buffer_transitions = 50;
  config.buffer_scope = BufferScope::kPerWorker;
  EXPECT_EQ(config.EpisodesPerBuffer(10, 3), 15);
  config.buffer_scope = BufferScope::kPooled;
  EXPECT_EQ(config.EpisodesPerBuffer(10, 3), 5);
}

// A new episode evicted from every buffer before the rollout call ends (possible once buffers
// are full) must stay readable for the normaliser's samples until ClearNew.
TEST_F(ModuleReplayTest, NewEpisodesStayReadableUntilTheRolloutCallEnds) {
  ReplayConfig config;
  config.buffer_transitions = 10;  // one episode per buffer: every store evicts
  ModuleReplay replay(env_, config, 1, 4);
  engine::Rng rng(1, "store");
  std::vector<engine::Episode> episodes;
  for (int i = 0; i < 4; ++i) {
    episodes.push_back(MakeEpisode(i % 2, i));
    replay.Store(episodes.back(), rng);
  }
  EXPECT_EQ(replay.store().live_episodes(), 4);  // all four held by the new list
  TransitionBatch batch;
  engine::Rng sample_rng(1, "normalizer");
  replay.SampleNew(400, sample_rng, batch);
  const int obs_dim = env_.layout().obs_dim;
  std::vector<int> seen(4, 0);
  for (int i = 0; i < batch.size(); ++i) {
    const engine::Episode& e = episodes[replay.store().episode_index(batch.slot[i])];
    const Eigen::Map<const Eigen::VectorXf> expected(e.obs.data() + batch.step[i] * obs_dim,
                                                     obs_dim);
    EXPECT_EQ(batch.data.o.col(i), expected);
    EXPECT_EQ(batch.module[i], e.module);  // no substitution for the normaliser samples
    ++seen[e.index];
  }
  for (int count : seen) EXPECT_GT(count, 50);
  replay.ClearNew();
  EXPECT_LE(replay.store().live_episodes(), 2);  // only what the buffers still hold
}

TEST_F(ModuleReplayTest, ProportionsMixLearningProgressWithUniform) {
  ModuleReplay replay(env_, ReplayConfig{}, 1, 4);
  engine::Rng rng(1, "store");
  EXPECT_EQ(replay.Proportions({1, 1, 1, 1}, 0.4), std::vector<double>(4, 0.0));  // no data yet
  replay.Store(MakeEpisode(0, 0), rng);
  const std::vector<double> p = replay.Proportions({0.3, 0.1, 0.0, 0.0}, 0.4);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
  EXPECT_NEAR(p[0], 0.1 + 0.6 * 0.75, 1e-12);
  EXPECT_NEAR(p[2], 0.1, 1e-12);
}

TEST_F(ModuleReplayTest, RelabelsWithFutureGoalsOfTheSampledModuleAndRecomputesRewards) {
  ModuleReplay replay(env_, ReplayConfig{}, 1, 4);
  engine::Rng rng(1, "store");
  std::vector<engine::Episode> episodes;
  for (int i = 0; i < 20; ++i) {
    episodes.push_back(MakeEpisode(i % 4, i));
    replay.Store(episodes.back(), rng);
  }
  TransitionBatch batch;
  engine::Rng sample_rng(1, "sample");
  const std::vector<double> p = replay.Proportions({0.0, 1.0, 0.0, 0.0}, 0.4);
  replay.Sample(p, 2000, sample_rng, batch);
  const engine::EnvLayout& layout = env_.layout();
  int relabeled = 0, kept = 0, successes = 0;
  std::vector<float> ag(layout.ag_dim);
  for (int i = 0; i < batch.size(); ++i) {
    const int m = batch.module[i];
    const int slot = batch.slot[i], t = batch.step[i];
    const engine::Episode& e = episodes[replay.store().episode_index(slot)];
    // One-hot descriptor, and a goal vector that is zero outside the module's slot.
    for (int k = 0; k < layout.num_modules(); ++k) {
      EXPECT_EQ(batch.data.descriptor(k, i), k == m ? 1.0f : 0.0f);
      if (k != m) {
        for (int d = 0; d < 2; ++d) EXPECT_EQ(batch.data.g(layout.goal_offset(k) + d, i), 0.0f);
      }
    }
    const float* g = batch.data.g.col(i).data() + layout.goal_offset(m);
    if (m == e.module && g[0] == e.goal[t * layout.goal_dim() + layout.goal_offset(m)]) {
      ++kept;  // the episode's own goal (the 20 % that are not relabeled, or a coincidence)
    } else {
      // A relabeled goal is module m's achieved goal at some future step of the same episode.
      bool found = false;
      for (int tf = t + 1; tf <= 10 && !found; ++tf) {
        const float* a = e.ag.data() + tf * layout.ag_dim + layout.modules[m].ag_offset;
        found = a[0] == g[0] && a[1] == g[1];
      }
      EXPECT_TRUE(found) << "transition " << i;
      ++relabeled;
    }
    EXPECT_EQ(batch.data.o.col(i),
              Eigen::Map<const Eigen::VectorXf>(e.obs.data() + t * layout.obs_dim, layout.obs_dim));
    env_.AchievedGoal(e.obs.data() + (t + 1) * layout.obs_dim, ag.data());
    EXPECT_EQ(batch.data.r(0, i), env_.Reward(m, ag.data(), g));
    successes += batch.data.r(0, i) == 0.0f;
  }
  EXPECT_NEAR(relabeled / 2000.0, 0.8, 0.04);
  EXPECT_GT(successes, 50);  // future goals include t+1, whose reward is 0
  // Most transitions train module 1 (weight 1), the rest are spread by the ε term.
  const int module1 = static_cast<int>(std::count(batch.module.begin(), batch.module.end(), 1));
  EXPECT_GT(module1, 0.6 * 0.8 * 2000);
}

}  // namespace
}  // namespace im3hrl::algorithms::replay
