// Save/Load of the replay (ModuleReplay with its EpisodeStore) and of the module selector, the
// state a checkpoint needs besides the networks: bit-exact round trips, checked by what the
// loaded copies do next (the same samples, the same evictions, the same probabilities) beside
// the originals, and refusals of a mismatched configuration.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "algorithms/agents/random_agent.h"
#include "algorithms/curriculum/module_selector.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"
#include "engine/run/trial_runner.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/algorithms/temp_h5_file.h"

namespace im3hrl::algorithms {
namespace {

namespace h5 = engine::h5;

bool SameBits(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

bool SameBatch(const replay::TransitionBatch& a, const replay::TransitionBatch& b) {
  return SameBits(a.data.o, b.data.o) && SameBits(a.data.o2, b.data.o2) &&
         SameBits(a.data.g, b.data.g) && SameBits(a.data.u, b.data.u) &&
         SameBits(a.data.r, b.data.r) && SameBits(a.data.descriptor, b.data.descriptor) &&
         a.module == b.module && a.slot == b.slot && a.step == b.step &&
         a.future_step == b.future_step;
}

class ReplayStateTest : public ::testing::Test {
 protected:
  ReplayStateTest() : env_(Config()), agent_(agents::RandomAgentConfig{}, env_.layout()) {
    config_.buffer_transitions = 60;  // 6 episodes of 10 steps: evictions and freed slots happen
  }
  static sim::fixtures::PointMassConfig Config() {
    sim::fixtures::PointMassConfig config;
    config.modules = {"reach", "reach", "distractor"};
    config.episode_steps = 10;
    return config;
  }
  // Episodes [first, last) stored four per rollout call, as a trial does.
  void StoreEpisodes(replay::ModuleReplay& replay, int first, int last) {
    for (int i = first; i < last; ++i) {
      engine::Episode episode;
      engine::RunEpisode(env_, agent_, i % 3, engine::ActMode::kExplore, 1, "test", i, i, episode);
      engine::Rng rng(1, "store", static_cast<uint64_t>(i));
      replay.Store(episode, rng);
      if (i % 4 == 3) replay.ClearNew();
    }
  }

  sim::fixtures::PointMassEnv env_;
  agents::RandomAgent agent_;
  replay::ReplayConfig config_;
};

TEST_F(ReplayStateTest, ALoadedReplayBehavesExactlyAsTheOriginal) {
  replay::ModuleReplay original(env_, config_, 1, 4);
  StoreEpisodes(original, 0, 42);  // mid-call: two new episodes pending
  ASSERT_TRUE(original.has_new());
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "replay").get(), original);
  file.Reopen();
  replay::ModuleReplay loaded(env_, config_, 1, 4);
  LoadFrom(h5::OpenGroup(file.get(), "replay").get(), loaded);
  EXPECT_EQ(loaded.store().live_episodes(), original.store().live_episodes());
  for (int b = 0; b < original.num_buffers(); ++b) {
    EXPECT_EQ(loaded.buffer_size(b), original.buffer_size(b));
  }
  const std::vector<double> proportions = {0.3, 0.3, 0.4};
  replay::TransitionBatch a, b;
  for (uint64_t k = 0; k < 3; ++k) {
    engine::Rng ra(2, "sample", k), rb(2, "sample", k);
    original.Sample(proportions, 64, ra, a);
    loaded.Sample(proportions, 64, rb, b);
    EXPECT_TRUE(SameBatch(a, b)) << "sample " << k;
  }
  engine::Rng na(3, "new"), nb(3, "new");
  original.SampleNew(16, na, a);
  loaded.SampleNew(16, nb, b);
  EXPECT_TRUE(SameBatch(a, b)) << "the pending new episodes";
  // Going on: the same evictions and slot reuse, hence the same samples later.
  StoreEpisodes(original, 42, 90);
  StoreEpisodes(loaded, 42, 90);
  engine::Rng ra(4, "sample"), rb(4, "sample");
  original.Sample(proportions, 64, ra, a);
  loaded.Sample(proportions, 64, rb, b);
  EXPECT_TRUE(SameBatch(a, b)) << "after 48 more episodes";
}

TEST_F(ReplayStateTest, AReplayOfAnotherSizeIsRefused) {
  replay::ModuleReplay original(env_, config_, 1, 4);
  StoreEpisodes(original, 0, 8);
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "replay").get(), original);
  replay::ReplayConfig bigger = config_;
  bigger.buffer_transitions = 120;
  replay::ModuleReplay other(env_, bigger, 1, 4);
  EXPECT_THROW(LoadFrom(h5::OpenGroup(file.get(), "replay").get(), other), engine::InputError);
}

// A damaged checkpoint whose slot bookkeeping contradicts itself is refused when loaded, not
// found out later by an out-of-range write: a free slot listed twice or out of range, a module
// index beyond the env's, a buffer naming a free slot.
TEST_F(ReplayStateTest, ALoadedReplayWithInconsistentSlotsIsRefused) {
  replay::ModuleReplay original(env_, config_, 1, 4);
  StoreEpisodes(original, 0, 42);
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "replay").get(), original);
  const std::vector<int> saved_modules =
      h5::ReadInts(h5::OpenGroup(file.get(), "replay/store").get(), "modules");
  const std::vector<int32_t> modules(saved_modules.begin(), saved_modules.end());
  const auto live = std::find_if(modules.begin(), modules.end(), [](int m) { return m >= 0; });
  const auto empty = std::find(modules.begin(), modules.end(), -1);
  ASSERT_NE(live, modules.end());
  ASSERT_NE(empty, modules.end()) << "the fixture should leave a store slot unused";
  const int live_slot = static_cast<int>(live - modules.begin());
  const int empty_slot = static_cast<int>(empty - modules.begin());
  int copies = 0;  // each damaged copy in its own group of the one file
  const auto damaged = [&](const std::string& dataset, const std::vector<int32_t>& values) {
    const std::string name = "copy_" + std::to_string(copies++);
    SaveTo(h5::CreateGroup(file.get(), name).get(), original);
    h5::Hid group = h5::OpenGroup(file.get(), name);
    H5Ldelete(group.get(), dataset.c_str(), H5P_DEFAULT);
    h5::WriteInts(group.get(), dataset, values);
    replay::ModuleReplay loaded(env_, config_, 1, 4);
    EXPECT_THROW(LoadFrom(group.get(), loaded), engine::InputError) << dataset;
  };
  damaged("store/free", {live_slot});  // a live slot listed as free
  damaged("store/free", {1 << 20});    // beyond the store
  std::vector<int32_t> bad_module = modules;
  bad_module[live_slot] = 7;  // the env has 3 modules
  damaged("store/modules", bad_module);
  damaged("buffer_0", {empty_slot});  // a buffer naming a slot that holds no episode
}

TEST(ModuleSelectorState, ALoadedSelectorBehavesExactlyAsTheOriginal) {
  curriculum::ModuleSelectorConfig config;
  config.selection = curriculum::Selection::kClp;
  config.window = 5;  // queues overflow their two windows below
  curriculum::ModuleSelector original(config, 3);
  engine::Rng outcomes(5, "outcomes");
  for (int i = 0; i < 40; ++i) original.Record(i % 3, outcomes.Uniform() < 0.2 + 0.02 * i);
  original.Update();
  TempFile file;
  SaveTo(h5::CreateGroup(file.get(), "selector").get(), original);
  file.Reopen();
  curriculum::ModuleSelector loaded(config, 3);
  LoadFrom(h5::OpenGroup(file.get(), "selector").get(), loaded);
  EXPECT_EQ(loaded.probabilities(), original.probabilities());
  EXPECT_EQ(loaded.Competence(), original.Competence());
  EXPECT_EQ(loaded.LearningProgress(), original.LearningProgress());
  for (int i = 0; i < 7; ++i) {
    original.Record(i % 3, i % 2 == 0);
    loaded.Record(i % 3, i % 2 == 0);
  }
  original.Update();
  loaded.Update();
  EXPECT_EQ(loaded.probabilities(), original.probabilities());
  engine::Rng ra(6, "pick"), rb(6, "pick");
  for (int i = 0; i < 20; ++i) EXPECT_EQ(original.Sample(ra), loaded.Sample(rb));

  curriculum::ModuleSelectorConfig wider = config;
  wider.window = 6;
  curriculum::ModuleSelector other(wider, 3);
  EXPECT_THROW(LoadFrom(h5::OpenGroup(file.get(), "selector").get(), other), engine::InputError);
  curriculum::ModuleSelector fewer(config, 2);
  EXPECT_THROW(LoadFrom(h5::OpenGroup(file.get(), "selector").get(), fewer), engine::InputError);
}

}  // namespace
}  // namespace im3hrl::algorithms
