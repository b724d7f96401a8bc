#include "algorithms/replay/episode_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"
#include "engine/run/trial_checkpoint.h"

namespace im3hrl::algorithms::replay {
namespace {

// The folder the group's file keeps external blocks in ("" for none: the blocks go inline).
std::string ExternalBlocksDirOf(hid_t group) {
  engine::h5::Hid file(H5Iget_file_id(group), H5Fclose);
  engine::h5::Check(file.get(), "the file of an episode store group");
  engine::h5::Hid root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  engine::h5::Check(root.get(), "the root group of an episode store's file");
  if (H5Aexists(root.get(), engine::kExternalBlocksDirAttribute) <= 0) return "";
  return engine::h5::ReadStringAttribute(root.get(), engine::kExternalBlocksDirAttribute);
}

// The group's path as a file-name prefix ("/agent/replay/store" → "agent.replay.store"), so
// that the stores of one checkpoint keep apart.
std::string StoreFilePrefix(hid_t group) {
  char name[1024];
  const ssize_t length = H5Iget_name(group, name, sizeof(name));
  engine::h5::Check(length, "the name of an episode store group");
  std::string prefix(name, std::min<size_t>(static_cast<size_t>(length), sizeof(name) - 1));
  while (!prefix.empty() && prefix.front() == '/') prefix.erase(prefix.begin());
  std::replace(prefix.begin(), prefix.end(), '/', '.');
  return prefix.empty() ? "store" : prefix;
}

// The file an external link `name` in `group` points to; "" if it is not an external link.
std::string ExternalLinkTarget(hid_t group, const std::string& name) {
  H5L_info_t info;
  if (H5Lget_info(group, name.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_EXTERNAL) {
    return "";
  }
  std::vector<char> value(info.u.val_size);
  engine::h5::Check(H5Lget_val(group, name.c_str(), value.data(), value.size(), H5P_DEFAULT),
                    "the target of " + name);
  unsigned flags = 0;
  const char* file = nullptr;
  const char* object = nullptr;
  engine::h5::Check(H5Lunpack_elink_val(value.data(), value.size(), &flags, &file, &object),
                    "the target of " + name);
  return file != nullptr ? file : "";
}

// fsync of a file or folder; a failure throws naming it (a checkpoint must not link a block that
// may not be on disk).
void SyncToDisk(const std::string& path, int flags) {
  const int fd = open(path.c_str(), flags);
  if (fd < 0 || fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    if (fd >= 0) close(fd);
    throw std::runtime_error("cannot sync " + path + " to disk: " + reason);
  }
  close(fd);
}

}  // namespace

EpisodeStore::EpisodeStore(const engine::EnvLayout& layout, int capacity_episodes, bool full_goals)
    : steps_(layout.episode_steps),
      obs_dim_(layout.obs_dim),
      action_dim_(layout.action_dim),
      max_goal_dim_(0),
      full_goals_(full_goals),
      goal_width_(0),
      goal_dim_total_(layout.goal_dim()) {
  IM3HRL_DEMAND(capacity_episodes >= 1, "capacity " << capacity_episodes);
  for (int m = 0; m < layout.num_modules(); ++m) {
    goal_offsets_in_vector_.push_back(layout.goal_offset(m));
    goal_dims_.push_back(layout.modules[m].goal_dim);
    max_goal_dim_ = std::max(max_goal_dim_, layout.modules[m].goal_dim);
  }
  goal_width_ = full_goals_ ? goal_dim_total_ : max_goal_dim_;
  action_offset_ = size_t(steps_ + 1) * obs_dim_;
  goal_offset_ = action_offset_ + size_t(steps_) * action_dim_;
  floats_per_episode_ = goal_offset_ + size_t(steps_) * goal_width_;
  references_.assign(capacity_episodes, 0);
  modules_.assign(capacity_episodes, -1);
  episode_indices_.assign(capacity_episodes, -1);
  blocks_.resize((capacity_episodes + kBlockEpisodes - 1) / kBlockEpisodes);
  block_files_.resize(blocks_.size());
  block_changed_.assign(blocks_.size(), 1);
}

float* EpisodeStore::MutableData(int slot) {
  block_changed_[slot / kBlockEpisodes] = 1;
  std::unique_ptr<float[]>& block = blocks_[slot / kBlockEpisodes];
  if (!block) block.reset(new float[kBlockEpisodes * floats_per_episode_]);
  return block.get() + size_t(slot % kBlockEpisodes) * floats_per_episode_;
}

int EpisodeStore::Add(const engine::Episode& episode) {
  IM3HRL_DEMAND(episode.steps == steps_, "episode of " << episode.steps << " steps");
  int slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    IM3HRL_DEMAND(next_unused_ < capacity(), "episode store full (" << capacity() << ")");
    slot = next_unused_++;
  }
  float* data = MutableData(slot);
  std::memcpy(data, episode.obs.data(), sizeof(float) * (steps_ + 1) * obs_dim_);
  std::memcpy(data + action_offset_, episode.actions.data(), sizeof(float) * steps_ * action_dim_);
  const int m = episode.module;
  float* goals = data + goal_offset_;
  if (full_goals_) {
    std::copy(episode.goal.begin(), episode.goal.end(), goals);
  } else {
    std::fill(goals, goals + size_t(steps_) * goal_width_, 0.0f);
    for (int t = 0; t < steps_; ++t) {
      const float* g =
          episode.goal.data() + size_t(t) * goal_dim_total_ + goal_offsets_in_vector_[m];
      std::copy(g, g + goal_dims_[m], goals + size_t(t) * goal_width_);
    }
  }
  modules_[slot] = m;
  episode_indices_[slot] = episode.index;
  references_[slot] = 0;
  ++live_;
  return slot;
}

void EpisodeStore::Release(int slot) {
  IM3HRL_DEMAND(references_[slot] > 0, "release of unreferenced slot " << slot);
  if (--references_[slot] == 0) {
    modules_[slot] = -1;
    free_.push_back(slot);
    --live_;
  }
}

size_t EpisodeStore::allocated_bytes() const {
  size_t blocks = 0;
  for (const auto& b : blocks_) blocks += b ? 1 : 0;
  return blocks * kBlockEpisodes * floats_per_episode_ * sizeof(float);
}

int EpisodeStore::SampleLiveSlot(engine::Rng& rng) const {
  IM3HRL_DEMAND(live_ > 0, "sampling an empty episode store");
  for (;;) {
    const int slot = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(next_unused_)));
    if (modules_[slot] >= 0) return slot;
  }
}

namespace {

std::vector<int32_t> ToInt32(const std::vector<int>& v) { return {v.begin(), v.end()}; }

}  // namespace

void EpisodeStore::Save(hid_t group) const {
  namespace h5 = engine::h5;
  h5::WriteAttribute(group, "capacity", int64_t{capacity()});
  h5::WriteAttribute(group, "floats_per_episode", static_cast<int64_t>(floats_per_episode_));
  h5::WriteAttribute(group, "next_unused", int64_t{next_unused_});
  h5::WriteAttribute(group, "live", int64_t{live_});
  h5::WriteInts(group, "references", ToInt32(references_));
  h5::WriteInts(group, "modules", ToInt32(modules_));
  h5::WriteInts(group, "free", ToInt32(free_));
  const std::vector<double> indices(episode_indices_.begin(), episode_indices_.end());
  h5::WriteDoubles(group, "episode_indices", indices.data(), indices.size());
  const std::string dir = ExternalBlocksDirOf(group);
  if (!dir.empty()) {
    SaveExternalBlocks(group, dir);
    return;
  }
  const int used_blocks = (next_unused_ + kBlockEpisodes - 1) / kBlockEpisodes;
  for (int b = 0; b < used_blocks; ++b) {
    const int episodes = std::min(kBlockEpisodes, next_unused_ - b * kBlockEpisodes);
    h5::WriteFloats(group, "block_" + std::to_string(b), blocks_[b].get(),
                    size_t(episodes) * floats_per_episode_);
  }
}

void EpisodeStore::SaveExternalBlocks(hid_t group, const std::string& dir) const {
  engine::h5::WriteAttribute(group, "save_generation", save_generation_ + 1);
  namespace h5 = engine::h5;
  namespace fs = std::filesystem;
  const std::string prefix = StoreFilePrefix(group);
  std::error_code ignored;
  if (!swept_) {
    // Files of this store that no saved checkpoint refers to: an interrupted save's, or an
    // earlier run's (a run without --resume starts its checkpoints afresh).
    std::set<std::string> kept(block_files_.begin(), block_files_.end());
    for (const fs::directory_entry& entry : fs::directory_iterator(dir, ignored)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(prefix + ".", 0) == 0 && !kept.count(entry.path().string())) {
        fs::remove(entry.path(), ignored);
      }
    }
    swept_ = true;
  }
  // The checkpoint that used these files has been replaced whole by the last save's.
  for (const std::string& path : replaced_files_) fs::remove(path, ignored);
  replaced_files_.clear();
  ++save_generation_;
  const int used_blocks = (next_unused_ + kBlockEpisodes - 1) / kBlockEpisodes;
  for (int b = 0; b < used_blocks; ++b) {
    if (block_changed_[b] || block_files_[b].empty()) {
      const std::string path = dir + "/" + prefix + ".block_" + std::to_string(b) + ".g" +
                               std::to_string(save_generation_) + ".h5";
      {
        h5::Hid file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
        h5::Check(file.get(), "create episode block file " + path + h5::LastOsReason());
        const int episodes = std::min(kBlockEpisodes, next_unused_ - b * kBlockEpisodes);
        h5::WriteFloats(file.get(), "floats", blocks_[b].get(),
                        size_t(episodes) * floats_per_episode_);
      }
      SyncToDisk(path, O_RDONLY);  // before the checkpoint that links it is renamed into place
      if (!block_files_[b].empty()) replaced_files_.push_back(block_files_[b]);
      block_files_[b] = path;
      block_changed_[b] = 0;
      ++external_blocks_written_;
    }
    h5::Check(H5Lcreate_external(block_files_[b].c_str(), "floats", group,
                                 ("block_" + std::to_string(b)).c_str(), H5P_DEFAULT, H5P_DEFAULT),
              "link episode block " + std::to_string(b) + " to " + block_files_[b]);
  }
  SyncToDisk(dir, O_RDONLY | O_DIRECTORY);  // the new files' names
}

void EpisodeStore::Load(hid_t group) {
  namespace h5 = engine::h5;
  const int64_t capacity_saved = h5::ReadInt64Attribute(group, "capacity");
  const int64_t floats_saved = h5::ReadInt64Attribute(group, "floats_per_episode");
  if (capacity_saved != capacity() || floats_saved != static_cast<int64_t>(floats_per_episode_)) {
    throw engine::InputError("saved episode store holds " + std::to_string(capacity_saved) +
                             " episodes of " + std::to_string(floats_saved) + " floats; this one " +
                             std::to_string(capacity()) + " of " +
                             std::to_string(floats_per_episode_));
  }
  const int64_t next = h5::ReadInt64Attribute(group, "next_unused");
  const int64_t live = h5::ReadInt64Attribute(group, "live");
  if (next < 0 || next > capacity() || live < 0 || live > next) {
    throw engine::InputError("saved episode store counts are inconsistent");
  }
  references_ = engine::h5::ReadInts(group, "references", capacity());
  modules_ = engine::h5::ReadInts(group, "modules", capacity());
  free_ = engine::h5::ReadInts(group, "free");
  const std::vector<double> indices = h5::ReadDoubles(group, "episode_indices");
  if (static_cast<int>(indices.size()) != capacity()) {
    throw engine::InputError("saved episode_indices has the wrong size");
  }
  episode_indices_.assign(indices.begin(), indices.end());
  next_unused_ = static_cast<int>(next);
  live_ = static_cast<int>(live);
  // Every used slot is either live (a module, references >= 0) or free (module -1, listed in
  // free_ exactly once); slots never used are empty. A damaged file would otherwise index out of
  // range later.
  const int n_modules = static_cast<int>(goal_dims_.size());
  std::vector<char> listed(capacity(), 0);
  for (int slot : free_) {
    if (slot < 0 || slot >= next_unused_ || listed[slot] || modules_[slot] != -1) {
      throw engine::InputError("saved episode store lists slot " + std::to_string(slot) +
                               " as free wrongly");
    }
    listed[slot] = 1;
  }
  int counted = 0;
  for (int slot = 0; slot < capacity(); ++slot) {
    const int m = modules_[slot];
    const bool used = slot < next_unused_;
    if (m < -1 || m >= n_modules || references_[slot] < 0 || (!used && m != -1) ||
        (used && m == -1 && !listed[slot]) || (m == -1 && references_[slot] != 0)) {
      throw engine::InputError("saved episode store slot " + std::to_string(slot) +
                               " is inconsistent (module " + std::to_string(m) + ", references " +
                               std::to_string(references_[slot]) + ")");
    }
    counted += m >= 0 ? 1 : 0;
  }
  if (counted != live_) throw engine::InputError("saved episode store counts are inconsistent");
  for (auto& block : blocks_) block.reset();
  const int used_blocks = (next_unused_ + kBlockEpisodes - 1) / kBlockEpisodes;
  block_files_.assign(blocks_.size(), "");
  replaced_files_.clear();
  swept_ = false;
  for (int b = 0; b < used_blocks; ++b) {
    const int episodes = std::min(kBlockEpisodes, next_unused_ - b * kBlockEpisodes);
    const std::string name = "block_" + std::to_string(b);
    const std::vector<float> values = h5::ReadFloats(group, name);
    if (values.size() != size_t(episodes) * floats_per_episode_) {
      throw engine::InputError("saved episode block " + std::to_string(b) + " has the wrong size");
    }
    std::copy(values.begin(), values.end(), MutableData(b * kBlockEpisodes));
    // A block read from a file of its own is unchanged until the next Add into it.
    block_files_[b] = ExternalLinkTarget(group, name);
    block_changed_[b] = block_files_[b].empty() ? 1 : 0;
  }
  if (H5Aexists(group, "save_generation") > 0) {
    save_generation_ = h5::ReadInt64Attribute(group, "save_generation");
  }
}

std::vector<int> EpisodeStore::ReadSlots(hid_t group, const std::string& name) const {
  std::vector<int> slots = engine::h5::ReadInts(group, name);
  for (int slot : slots) {
    if (slot < 0 || slot >= capacity()) {
      throw engine::InputError("saved " + name + " names slot " + std::to_string(slot) + " of " +
                               std::to_string(capacity()));
    }
    if (modules_[slot] < 0) {
      throw engine::InputError("saved " + name + " names the free store slot " +
                               std::to_string(slot));
    }
  }
  return slots;
}

}  // namespace im3hrl::algorithms::replay
