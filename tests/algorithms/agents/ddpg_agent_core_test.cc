#include "algorithms/agents/ddpg_agent_core.h"

#include <gtest/gtest.h>

#include <vector>

#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/exploration.h"
#include "algorithms/replay/module_replay.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/agent_fixtures.h"

namespace im3hrl::algorithms::agents {
namespace {

constexpr uint64_t kSeed = 7;

class DdpgAgentCoreTest : public ::testing::Test {
 protected:
  DdpgAgentCoreTest()
      : env_(PointMassTask({"reach", "reach", "distractor"})), schedule_(SmallSchedule(1, 1, 0)) {
    config_.ddpg.hidden_units = 16;
  }

  learners::DdpgDims Dims() const {
    const engine::EnvLayout& layout = env_.layout();
    return {layout.obs_dim, layout.num_modules(), layout.goal_dim(), layout.action_dim};
  }
  engine::Episode MakeEpisode(int module, int index) {
    agents::RandomAgent random(agents::RandomAgentConfig{}, env_.layout());
    engine::Episode episode;
    engine::RunEpisode(env_, random, module, engine::ActMode::kExplore, 1, "test", index, index,
                       episode);
    return episode;
  }

  sim::fixtures::PointMassEnv env_;
  engine::ScheduleConfig schedule_;
  LearnerConfig config_;
};

uint64_t FirstDraw(engine::Rng rng) { return rng.NextU64(); }

TEST_F(DdpgAgentCoreTest, StreamsAreNamedAndIndexedByTheirOwnCounters) {
  DdpgAgentCore core(config_, {env_, schedule_, kSeed});
  EXPECT_EQ(FirstDraw(core.NextStoreStream()), FirstDraw({kSeed, "agent.store", 0}));
  EXPECT_EQ(FirstDraw(core.NextStoreStream()), FirstDraw({kSeed, "agent.store", 1}));
  // The replay counter is its own: two stored episodes do not move it.
  EXPECT_EQ(FirstDraw(core.NextReplayStream()), FirstDraw({kSeed, "agent.replay", 0}));
  EXPECT_EQ(FirstDraw(core.NextReplayStream()), FirstDraw({kSeed, "agent.replay", 1}));
  EXPECT_EQ(FirstDraw(core.ExpertStream(3)), FirstDraw({kSeed, "agent.expert", 3}));
  EXPECT_EQ(core.replay_batch(), schedule_.workers * schedule_.batch_size);
}

TEST_F(DdpgAgentCoreTest, LearnersStartFromTheInitStreamOfTheirExpert) {
  const DdpgAgentCore core(config_, {env_, schedule_, kSeed});
  engine::Rng init(kSeed, "agent.init", 2);
  learners::Ddpg expected(config_.ddpg, Dims(), init);
  learners::Ddpg expert2 = core.NewLearner(Dims(), 2);
  EXPECT_EQ(expert2.actor().params(), expected.actor().params());
  EXPECT_EQ(expert2.critic().params(), expected.critic().params());
  EXPECT_NE(core.NewLearner(Dims()).actor().params(), expected.actor().params());
}

TEST_F(DdpgAgentCoreTest, NoiseOnlyWhenExploring) {
  DdpgAgentCore core(config_, {env_, schedule_, kSeed});
  learners::Ddpg ddpg = core.NewLearner(Dims());
  std::vector<float> obs(env_.layout().obs_dim, 0.3f), goal(env_.layout().goal_dim(), 0.1f);
  const float* descriptor = core.Descriptor(1);
  EXPECT_EQ(std::vector<float>(descriptor, descriptor + 3), (std::vector<float>{0, 1, 0}));

  float plain[2], exploit[2], explore[2];
  ddpg.Act(obs.data(), descriptor, goal.data(), plain);
  engine::Rng rng(1, "act");
  core.ActWithNoise(ddpg, 0, obs.data(), descriptor, goal.data(), engine::ActMode::kExploit, rng,
                    exploit);
  EXPECT_EQ(exploit[0], plain[0]);
  EXPECT_EQ(exploit[1], plain[1]);
  EXPECT_EQ(rng.draws(), 0u);

  engine::Rng copy = rng;
  float noisy[2] = {plain[0], plain[1]};
  learners::AddExplorationNoise(config_.noise_eps, config_.random_eps, config_.ddpg.max_u, copy,
                                noisy, 2);
  core.ActWithNoise(ddpg, 0, obs.data(), descriptor, goal.data(), engine::ActMode::kExplore, rng,
                    explore);
  EXPECT_EQ(explore[0], noisy[0]);
  EXPECT_EQ(explore[1], noisy[1]);
  EXPECT_NE(explore[0], plain[0]);
}

TEST_F(DdpgAgentCoreTest, NormalizerSeesTheRolloutCallsEpisodesFromTheNormalizerStream) {
  DdpgAgentCore core(config_, {env_, schedule_, kSeed});
  learners::Ddpg ddpg = core.NewLearner(Dims()), reference = core.NewLearner(Dims());
  replay::ModuleReplay replay(env_, replay::ReplayConfig{}, schedule_.workers, 4);
  replay::ModuleReplay reference_replay(env_, replay::ReplayConfig{}, schedule_.workers, 4);

  core.FeedNormalizer(replay, ddpg);  // rollout call 0 stored nothing: no statistics
  EXPECT_EQ(ddpg.obs_normalizer().count(), reference.obs_normalizer().count());

  const engine::Episode episode = MakeEpisode(0, 0);
  engine::Rng store(1, "store"), reference_store(1, "store");
  replay.Store(episode, store);
  reference_replay.Store(episode, reference_store);
  core.FeedNormalizer(replay, ddpg);  // rollout call 1
  EXPECT_FALSE(replay.has_new());

  const int count = config_.normalizer_samples * schedule_.workers;
  replay::TransitionBatch batch;
  engine::Rng rng(kSeed, "agent.normalizer", 1);
  reference_replay.SampleNew(count, rng, batch);
  reference.UpdateNormalizers(batch.data.o, batch.data.g);
  EXPECT_EQ(ddpg.obs_normalizer().count(), reference.obs_normalizer().count());
  EXPECT_GT(ddpg.obs_normalizer().count(), count);
  EXPECT_EQ(ddpg.obs_normalizer().mean(), reference.obs_normalizer().mean());
  EXPECT_EQ(ddpg.goal_normalizer().mean(), reference.goal_normalizer().mean());
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
