// algorithms/agents/ddpg_agent_core.h — what CURIOUS, MG-ME and flat HER+DDPG do identically
// around their DDPG learners: the named random streams with the counters that index them, the
// behaviour noise on the learner's action, and the normaliser feed after a rollout call.
// Streams (seed = the trial's root seed):
//   "agent.init"        initial weights; index = the expert's module (MG-ME), else 0
//   "agent.store"       storage rule (evictions), one per stored episode
//   "agent.normalizer"  normaliser sample, one per rollout call
//   "agent.replay"      minibatch, one per DDPG update
//   "agent.expert"      MG-ME's learning-progress draw of the next expert, one per epoch
// Each stream's name and index are part of every recorded result: changing one changes every
// trial's numbers (and the pinned golden hash).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "algorithms/agents/learner_common.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/transition_batch.h"
#include "engine/core/agent.h"
#include "engine/core/rng.h"
#include "engine/core/schedule.h"
#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::agents {

class DdpgAgentCore {
 public:
  DdpgAgentCore(const LearnerConfig& config, const engine::AgentContext& context);

  // A learner initialised from "agent.init" with index `expert`.
  learners::Ddpg NewLearner(const learners::DdpgDims& dims, int expert = 0) const;
  // "agent.store" for the next stored episode.
  engine::Rng NextStoreStream() { return {seed_, "agent.store", static_cast<uint64_t>(stored_++)}; }
  // "agent.replay" for the next update.
  engine::Rng NextReplayStream() {
    return {seed_, "agent.replay", static_cast<uint64_t>(updates_++)};
  }
  // "agent.normalizer" for the next rollout call (FeedNormalizer draws from it).
  engine::Rng NextNormalizerStream() {
    return {seed_, "agent.normalizer", static_cast<uint64_t>(rollout_calls_++)};
  }
  engine::Rng ExpertStream(int64_t epoch) const {
    return {seed_, "agent.expert", static_cast<uint64_t>(epoch)};
  }

  // The one-hot descriptor of `module` (a table: valid as long as the core).
  const float* Descriptor(int module) const {
    return descriptors_.data() + static_cast<size_t>(module) * num_modules_;
  }
  // Acting lanes (Agent::PrepareLanes): one set of acting buffers per lane; returns `lanes`.
  int PrepareLanes(int lanes);
  // Lane `lane`'s buffers (0 ≤ lane < the lanes prepared; lane 0 always exists).
  learners::ActBuffers& lane_buffers(int lane) { return lanes_[lane]; }
  // `ddpg`'s action on `lane`; with kExplore plus the behaviour noise (noise_eps, random_eps)
  // from `rng`. Lanes may act at once: each touches only its own buffers.
  void ActWithNoise(const learners::Ddpg& ddpg, int lane, const float* obs, const float* descriptor,
                    const float* goal, engine::ActMode mode, engine::Rng& rng, float* action);
  // End of a rollout call: normalizer_samples × workers HER-relabelled transitions of the episodes
  // stored since the last call update `ddpg`'s normalisers (the reference's store_episode feeds
  // them this way, so the statistics see relabelled goals); clears the replay's new-episode mark.
  // The "agent.normalizer" index advances with every call, whether or not anything was stored.
  template <typename Replay>
  void FeedNormalizer(Replay& replay, learners::Ddpg& ddpg);

  // The stream counters, for checkpoints (attributes of `group`).
  void ArchiveCounters(engine::StateArchive& a);

  const engine::ScheduleConfig& schedule() const { return schedule_; }
  // Transitions per update: workers × batch_size.
  int replay_batch() const { return schedule_.workers * schedule_.batch_size; }

 private:
  LearnerConfig config_;
  engine::ScheduleConfig schedule_;
  uint64_t seed_;
  int threads_;
  engine::Team* team_;
  int action_dim_;
  int num_modules_;
  std::vector<std::pair<int, int>> goal_slots_;  // each module's [first, last) in the goal vector
  std::vector<float> descriptors_;               // one-hot rows, module-major
  std::vector<learners::ActBuffers> lanes_;
  replay::TransitionBatch normalizer_batch_;
  int64_t stored_ = 0, rollout_calls_ = 0, updates_ = 0;
};

template <typename Replay>
void DdpgAgentCore::FeedNormalizer(Replay& replay, learners::Ddpg& ddpg) {
  engine::Rng rng = NextNormalizerStream();
  const int count = config_.normalizer_samples * schedule_.workers;
  if (replay.has_new() && count > 0) {
    replay.SampleNew(count, rng, normalizer_batch_);
    ddpg.UpdateNormalizers(normalizer_batch_.data.o, normalizer_batch_.data.g);
  }
  replay.ClearNew();
}

}  // namespace im3hrl::algorithms::agents
