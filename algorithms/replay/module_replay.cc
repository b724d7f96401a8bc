#include "algorithms/replay/module_replay.h"

#include <algorithm>
#include <cmath>

#include "algorithms/curriculum/module_selector.h"
#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::algorithms::replay {
namespace {

int DistinctBuffers(const engine::EnvLayout& layout, bool share_distractors) {
  int achievable = 0, distractors = 0;
  for (const engine::ModuleInfo& m : layout.modules) (m.achievable ? achievable : distractors)++;
  return achievable + (share_distractors ? std::min(distractors, 1) : distractors);
}

}  // namespace

void ReplayConfig::Validate() const {
  engine::Require(buffer_transitions >= 1, "buffer_transitions", buffer_transitions,
                  "must be at least 1");
  engine::Require(replay_k >= 0, "replay_k", replay_k, "must be at least 0");
  engine::Require(change_threshold >= 0, "change_threshold", change_threshold, "must be >= 0");
}

int ReplayConfig::EpisodesPerBuffer(int episode_steps, int workers) const {
  const int64_t per_worker = std::max(1, buffer_transitions / episode_steps);
  const int64_t episodes =
      buffer_scope == BufferScope::kPerWorker ? per_worker * workers : per_worker;
  return StoreCapacity(1, episodes, 0);
}

int ReplayConfig::StoreCapacity(int64_t buffers, int64_t per_buffer, int64_t extra) const {
  // Factors are ints, so the product fits 64 bits; compare before narrowing.
  const int64_t total = buffers * per_buffer + extra;
  engine::Require(total <= kMaxStoredEpisodes, "buffer_transitions", buffer_transitions,
                  "the replay store would hold " + std::to_string(total) +
                      " episodes (buffers x episodes per buffer" +
                      (buffer_scope == BufferScope::kPerWorker ? std::string(" x workers") : "") +
                      "); at most " + std::to_string(kMaxStoredEpisodes));
  return static_cast<int>(total);
}

ModuleReplay::ModuleReplay(const engine::ModularGoalEnv& env, const ReplayConfig& config,
                           int workers, int new_episodes)
    : env_(env),
      layout_(env.layout()),
      config_(config),
      steps_(layout_.episode_steps),
      episodes_per_buffer_(config.EpisodesPerBuffer(layout_.episode_steps, workers)),
      // Every buffer full of distinct episodes, the current rollout call's new episodes that
      // all buffers have evicted again, and the newcomer being stored.
      store_(layout_,
             config.StoreCapacity(DistinctBuffers(layout_, config.share_distractor_buffers),
                                  episodes_per_buffer_, int64_t{new_episodes} + 1)) {
  int shared_distractor = -1;
  for (int m = 0; m < layout_.num_modules(); ++m) {
    if (!layout_.modules[m].achievable && config_.share_distractor_buffers) {
      if (shared_distractor < 0) {
        shared_distractor = static_cast<int>(modules_of_buffer_.size());
        modules_of_buffer_.emplace_back();
      }
      buffer_of_module_.push_back(shared_distractor);
      modules_of_buffer_[shared_distractor].push_back(m);
    } else {
      buffer_of_module_.push_back(static_cast<int>(modules_of_buffer_.size()));
      modules_of_buffer_.push_back({m});
    }
  }
  buffers_.resize(modules_of_buffer_.size());
  ag_scratch_.resize(layout_.ag_dim);
}

bool ModuleReplay::OutcomeChanged(const engine::Episode& episode, int module) const {
  const engine::ModuleInfo& info = layout_.modules[module];
  const float* first = episode.ag.data() + info.ag_offset;
  const float* last = episode.ag.data() + size_t(steps_) * layout_.ag_dim + info.ag_offset;
  for (int d = 0; d < info.goal_dim; ++d) {  // Stack: the cube part only (reference Q3)
    if (std::abs(last[d] - first[d]) > config_.change_threshold) return true;
  }
  return false;
}

int ModuleReplay::Store(const engine::Episode& episode, engine::Rng& rng) {
  std::vector<int> takers;
  for (int b = 0; b < num_buffers(); ++b) {
    for (int m : modules_of_buffer_[b]) {
      if (OutcomeChanged(episode, m)) {
        takers.push_back(b);
        break;
      }
    }
  }
  if (takers.empty()) return 0;  // the reference discards episodes that changed nothing
  // Evict first so that the store always has room for the newcomer.
  std::vector<int> positions;
  for (int b : takers) {
    std::vector<int>& buffer = buffers_[b];
    if (static_cast<int>(buffer.size()) < episodes_per_buffer_) {
      positions.push_back(-1);
    } else {
      const int position = static_cast<int>(rng.UniformInt(buffer.size()));
      store_.Release(buffer[position]);
      positions.push_back(position);
    }
  }
  const int slot = store_.Add(episode);
  for (size_t i = 0; i < takers.size(); ++i) {
    std::vector<int>& buffer = buffers_[takers[i]];
    if (positions[i] < 0) {
      buffer.push_back(slot);
    } else {
      buffer[positions[i]] = slot;
    }
    store_.Retain(slot);
  }
  store_.Retain(slot);  // the new list's reference, dropped by ClearNew
  new_slots_.push_back(slot);
  return static_cast<int>(takers.size());
}

std::vector<double> ModuleReplay::Proportions(const std::vector<double>& weights,
                                              double epsilon) const {
  const int n = layout_.num_modules();
  IM3HRL_DEMAND(static_cast<int>(weights.size()) == n, "one weight per module");
  std::vector<int> valid;
  for (int m = 0; m < n; ++m) {
    if (!buffers_[buffer_of_module_[m]].empty()) valid.push_back(m);
  }
  std::vector<double> proportions(n, 0.0);
  if (valid.empty()) return proportions;
  std::vector<double> valid_weights;
  for (int m : valid) valid_weights.push_back(weights[m]);
  const std::vector<double> mixed = curriculum::MixWithUniform(valid_weights, epsilon);
  for (size_t i = 0; i < valid.size(); ++i) proportions[valid[i]] = mixed[i];
  return proportions;
}

void ModuleReplay::WriteTransition(int slot, int t, bool relabel, int t_future, int module,
                                   TransitionBatch& batch, int column) const {
  const int target = relabel ? module : store_.module(slot);
  const engine::ModuleInfo& info = layout_.modules[target];
  const int goal_offset = layout_.goal_offset(target);
  auto goal = batch.data.g.col(column);
  goal.setZero();
  if (relabel) {
    env_.AchievedGoal(store_.obs(slot, t_future), ag_scratch_.data());
    for (int d = 0; d < info.goal_dim; ++d) goal(goal_offset + d) = ag_scratch_[info.ag_offset + d];
  } else {
    const float* stored = store_.goal_slot(slot, t);
    for (int d = 0; d < info.goal_dim; ++d) goal(goal_offset + d) = stored[d];
  }
  batch.CopyStep(store_, slot, t, column);
  if (batch.data.descriptor.rows() > 0) {
    batch.data.descriptor.col(column).setZero();
    batch.data.descriptor(target, column) = 1.0f;
  }
  env_.AchievedGoal(store_.obs(slot, t + 1), ag_scratch_.data());
  batch.data.r(0, column) = env_.Reward(target, ag_scratch_.data(), goal.data() + goal_offset);
  batch.module[column] = target;
  batch.future_step[column] = relabel ? t_future : -1;
}

void ModuleReplay::Sample(const std::vector<double>& proportions, int size, engine::Rng& rng,
                          TransitionBatch& batch) const {
  const int n = layout_.num_modules();
  batch.Resize(layout_.obs_dim, layout_.goal_dim(), n, layout_.action_dim, size);
  std::vector<int> counts(n, 0);
  std::vector<int> valid;
  int assigned = 0;
  for (int m = 0; m < n; ++m) {
    if (proportions[m] <= 0.0 || buffers_[buffer_of_module_[m]].empty()) continue;
    valid.push_back(m);
    counts[m] = static_cast<int>(std::floor(proportions[m] * size));
    assigned += counts[m];
  }
  IM3HRL_DEMAND(!valid.empty(), "sampling from empty replay");
  for (int i = 0; assigned < size; ++i, ++assigned) ++counts[valid[i % valid.size()]];
  const double future_p = config_.future_p();
  int column = 0;
  for (int m : valid) {
    const std::vector<int>& buffer = buffers_[buffer_of_module_[m]];
    for (int k = 0; k < counts[m]; ++k, ++column) {
      const int slot = buffer[rng.UniformInt(buffer.size())];
      const int t = static_cast<int>(rng.UniformInt(steps_));
      const bool relabel = rng.Uniform() < future_p;
      const int t_future = t + 1 + static_cast<int>(rng.Uniform() * (steps_ - t));
      WriteTransition(slot, t, relabel, std::min(t_future, steps_), m, batch, column);
    }
  }
}

void ModuleReplay::SampleNew(int n, engine::Rng& rng, TransitionBatch& batch) const {
  IM3HRL_DEMAND(!new_slots_.empty(), "no new episodes");
  batch.Resize(layout_.obs_dim, layout_.goal_dim(), layout_.num_modules(), layout_.action_dim, n);
  for (int i = 0; i < n; ++i) {
    const int slot = new_slots_[rng.UniformInt(new_slots_.size())];
    const int t = static_cast<int>(rng.UniformInt(steps_));
    const bool relabel = rng.Uniform() < config_.future_p();
    const int t_future = std::min(steps_, t + 1 + static_cast<int>(rng.Uniform() * (steps_ - t)));
    WriteTransition(slot, t, relabel, t_future, store_.module(slot), batch, i);
  }
}

int ModuleReplay::SampleRealTransitions(int n, engine::Rng& rng, Eigen::Ref<Eigen::MatrixXf> obs,
                                        Eigen::Ref<Eigen::MatrixXf> action,
                                        Eigen::Ref<Eigen::MatrixXf> next_obs) const {
  const int live = store_.live_episodes();
  if (live == 0 || n <= 0) return 0;
  IM3HRL_DEMAND(obs.cols() >= n && action.cols() >= n && next_obs.cols() >= n,
                "real-transition sample of " << n << " columns");
  for (int j = 0; j < n; ++j) {
    const int slot = store_.SampleLiveSlot(rng);
    const int t = static_cast<int>(rng.UniformInt(steps_));
    obs.col(j) = Eigen::Map<const Eigen::VectorXf>(store_.obs(slot, t), layout_.obs_dim);
    next_obs.col(j) = Eigen::Map<const Eigen::VectorXf>(store_.obs(slot, t + 1), layout_.obs_dim);
    action.col(j) = Eigen::Map<const Eigen::VectorXf>(store_.action(slot, t), layout_.action_dim);
  }
  return n;
}

void ModuleReplay::ClearNew() {
  for (int slot : new_slots_) store_.Release(slot);
  new_slots_.clear();
}

void ModuleReplay::Archive(engine::StateArchive& a) {
  a.Expect("buffers", static_cast<int64_t>(buffers_.size()),
           "saved replay has another number of module buffers");
  a.Child("store", store_);  // first: loading the slot lists checks them against it
  for (size_t b = 0; b < buffers_.size(); ++b) {
    store_.ArchiveSlots(a, "buffer_" + std::to_string(b), buffers_[b]);
    if (static_cast<int>(buffers_[b].size()) > episodes_per_buffer_) {
      throw engine::InputError("saved replay buffer " + std::to_string(b) + " holds " +
                               std::to_string(buffers_[b].size()) + " episodes, more than its " +
                               std::to_string(episodes_per_buffer_));
    }
  }
  store_.ArchiveSlots(a, "new_slots", new_slots_);
}

}  // namespace im3hrl::algorithms::replay
