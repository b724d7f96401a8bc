#include "algorithms/replay/episode_store.h"

#include <gtest/gtest.h>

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
