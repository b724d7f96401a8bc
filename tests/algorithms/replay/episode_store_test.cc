#include "algorithms/replay/episode_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "engine/results/hdf5_util.h"
#include "engine/run/trial_checkpoint.h"
#include "tests/algorithms/temp_h5_file.h"

namespace im3hrl::algorithms::replay {
namespace {

constexpr int kSteps = 4, kObs = 3, kAction = 2;

// Two modules with goal slots of 2 and 3 values: the modular goal vector has 5.
engine::EnvLayout Layout() {
  engine::EnvLayout layout;
  layout.obs_dim = kObs;
  layout.action_dim = kAction;
  layout.episode_steps = kSteps;
  layout.modules.resize(2);
  layout.modules[0] = {"a", 2, 0, 2, true};
  layout.modules[1] = {"b", 3, 2, 3, true};
  layout.ag_dim = 5;
  return layout;
}

// Every entry distinct (`seed` apart), so that a misplaced copy shows.
engine::Episode MakeEpisode(int module, int64_t index, float seed) {
  engine::Episode e;
  e.index = index;
  e.module = module;
  e.steps = kSteps;
  for (int i = 0; i < (kSteps + 1) * kObs; ++i) e.obs.push_back(seed + i);
  for (int i = 0; i < kSteps * kAction; ++i) e.actions.push_back(seed + 100 + i);
  for (int i = 0; i < kSteps * 5; ++i) e.goal.push_back(seed + 200 + i);
  return e;
}

TEST(EpisodeStore, KeepsObservationsActionsAndThePursuedModulesGoalSlot) {
  EpisodeStore store(Layout(), 8);
  const engine::Episode b = MakeEpisode(1, 42, 0.5f), a = MakeEpisode(0, 7, 1000.5f);
  const int slot_b = store.Add(b), slot_a = store.Add(a);
  EXPECT_EQ(store.module(slot_b), 1);
  EXPECT_EQ(store.episode_index(slot_b), 42);
  EXPECT_EQ(store.live_episodes(), 2);
  for (int t = 0; t <= kSteps; ++t) {
    for (int i = 0; i < kObs; ++i) EXPECT_EQ(store.obs(slot_b, t)[i], b.obs[t * kObs + i]);
  }
  for (int t = 0; t < kSteps; ++t) {
    for (int i = 0; i < kAction; ++i) {
      EXPECT_EQ(store.action(slot_a, t)[i], a.actions[t * kAction + i]);
    }
    // Module b's slot is entries 2..4 of the goal vector; module a's is 0..1, padded with 0.
    for (int i = 0; i < 3; ++i) EXPECT_EQ(store.goal_slot(slot_b, t)[i], b.goal[t * 5 + 2 + i]);
    EXPECT_EQ(store.goal_slot(slot_a, t)[0], a.goal[t * 5]);
    EXPECT_EQ(store.goal_slot(slot_a, t)[1], a.goal[t * 5 + 1]);
    EXPECT_EQ(store.goal_slot(slot_a, t)[2], 0.0f);
  }
}

TEST(EpisodeStore, FullGoalsKeepTheWholeGoalVector) {
  EpisodeStore store(Layout(), 2, /*full_goals=*/true);
  const engine::Episode e = MakeEpisode(0, 0, 3.0f);
  const int slot = store.Add(e);
  for (int t = 0; t < kSteps; ++t) {
    for (int i = 0; i < 5; ++i) EXPECT_EQ(store.goal_slot(slot, t)[i], e.goal[t * 5 + i]);
  }
}

TEST(EpisodeStore, ASlotIsFreedWhenItsLastReferenceGoesAndReusedLastFreedFirst) {
  EpisodeStore store(Layout(), 4);
  const int first = store.Add(MakeEpisode(0, 0, 0)), second = store.Add(MakeEpisode(1, 1, 0));
  EXPECT_NE(first, second);
  store.Retain(first);
  store.Retain(first);
  store.Retain(second);
  store.Release(first);
  EXPECT_EQ(store.live_episodes(), 2);  // one reference left
  store.Release(first);
  store.Release(second);
  EXPECT_EQ(store.live_episodes(), 0);
  EXPECT_EQ(store.Add(MakeEpisode(0, 2, 0)), second);  // the free list is LIFO
  EXPECT_EQ(store.Add(MakeEpisode(0, 3, 0)), first);
  EXPECT_EQ(store.episode_index(first), 3);  // the reused slot holds the new episode
}

TEST(EpisodeStore, MemoryGrowsIn256EpisodeBlocksAsEpisodesArrive) {
  EpisodeStore store(Layout(), 1000);
  EXPECT_EQ(store.capacity(), 1000);
  EXPECT_EQ(store.allocated_bytes(), 0u);
  // Per episode: 5 × 3 observations, 4 × 2 actions, 4 × 3 goal slots (the widest module's).
  const size_t block = 256 * (5 * 3 + 4 * 2 + 4 * 3) * sizeof(float);
  const engine::Episode e = MakeEpisode(0, 0, 0);
  store.Add(e);
  EXPECT_EQ(store.allocated_bytes(), block);
  for (int i = 1; i < 256; ++i) store.Add(e);
  EXPECT_EQ(store.allocated_bytes(), block);
  store.Add(e);
  EXPECT_EQ(store.allocated_bytes(), 2 * block);
}

}  // namespace
}  // namespace im3hrl::algorithms::replay

namespace im3hrl::algorithms::replay {
namespace {

// A checkpoint-like file: its root names the folder for external blocks, as
// engine/run/trial_checkpoint.cc writes it.
engine::h5::Hid CheckpointFile(const std::string& path, const std::string& blocks_dir) {
  engine::h5::Hid file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  engine::h5::Check(file.get(), "create " + path);
  engine::h5::WriteAttribute(file.get(), engine::kExternalBlocksDirAttribute, blocks_dir);
  return file;
}

int FilesIn(const std::string& dir) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) n += entry.is_regular_file();
  return n;
}

// Incremental saves: a block goes to a file of its own only when it changed; a later save's
// group links to the unchanged ones; the replaced file goes at the save after; a load through
// the links restores every slot; a store saved inline (no folder named) is as before.
TEST(EpisodeStore, CheckpointSavesWriteOnlyTheBlocksThatChanged) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("im3hrl_store_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "blocks");
  const std::string blocks = fs::absolute(dir / "blocks").string();
  EpisodeStore store(Layout(), 1000);
  for (int i = 0; i < 300; ++i) store.Add(MakeEpisode(i % 2, i, 1000.0f * i));  // blocks 0, 1
  auto save = [&](const std::string& name) {
    engine::h5::Hid file = CheckpointFile((dir / name).string(), blocks);
    SaveTo(engine::h5::CreateGroup(file.get(), "store").get(), store);
  };
  save("c1.h5");
  EXPECT_EQ(store.external_blocks_written(), 2);
  EXPECT_EQ(FilesIn(blocks), 2);
  store.Add(MakeEpisode(1, 300, -5.0f));  // slot 300: block 1 changes, block 0 does not
  save("c2.h5");
  EXPECT_EQ(store.external_blocks_written(), 3);
  EXPECT_EQ(FilesIn(blocks), 3);  // block 1's first file stays until c2 has replaced c1
  save("c3.h5");                  // nothing changed: no block written, the replaced one gone
  EXPECT_EQ(store.external_blocks_written(), 3);
  EXPECT_EQ(FilesIn(blocks), 2);

  EpisodeStore loaded(Layout(), 1000);
  {
    engine::h5::Hid file(H5Fopen((dir / "c3.h5").string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                         H5Fclose);
    LoadFrom(engine::h5::OpenGroup(file.get(), "store").get(), loaded);
  }
  ASSERT_EQ(loaded.live_episodes(), 301);
  for (int slot : {0, 255, 256, 299, 300}) {
    for (int t = 0; t <= kSteps; ++t) {
      EXPECT_EQ(std::memcmp(loaded.obs(slot, t), store.obs(slot, t), sizeof(float) * kObs), 0)
          << slot;
    }
  }
  // The loaded store knows its blocks' files: a save with nothing changed writes none.
  {
    engine::h5::Hid file = CheckpointFile((dir / "c4.h5").string(), blocks);
    SaveTo(engine::h5::CreateGroup(file.get(), "store").get(), loaded);
  }
  EXPECT_EQ(loaded.external_blocks_written(), 0);

  // Without the folder attribute the blocks are inline, and the file stands alone.
  {
    engine::h5::Hid file(
        H5Fcreate((dir / "inline.h5").string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
        H5Fclose);
    SaveTo(engine::h5::CreateGroup(file.get(), "store").get(), store);
  }
  EXPECT_EQ(store.external_blocks_written(), 3);
  fs::remove_all(blocks);
  EpisodeStore from_inline(Layout(), 1000);
  {
    engine::h5::Hid file(H5Fopen((dir / "inline.h5").string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                         H5Fclose);
    LoadFrom(engine::h5::OpenGroup(file.get(), "store").get(), from_inline);
  }
  EXPECT_EQ(std::memcmp(from_inline.obs(300, 0), store.obs(300, 0), sizeof(float) * kObs), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace im3hrl::algorithms::replay
