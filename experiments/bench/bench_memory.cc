#include "experiments/bench/bench_memory.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/random_agent.h"
#include "engine/core/build_info.h"
#include "engine/run/trial_checkpoint.h"
#include "engine/run/trial_runner.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {
namespace {

// A /proc/self/status field in KiB ("VmHWM", "VmRSS").
long StatusKib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

// The trial's checkpoint at this size: written (as a run writes it: .tmp, then renamed),
// checked as a resume checks it, read back into a fresh agent, which must then hold the same
// replay, and written again after one paper epoch of new episodes. 0 if all of that held.
int CheckpointFigures(const std::string& dir, algorithms::agents::CuriousAgent& agent,
                      const algorithms::agents::CuriousConfig& config,
                      sim::task::ModularFetchEnv& env, const engine::ScheduleConfig& schedule,
                      const engine::Episode& base, int stored) {
  const engine::EnvLayout& layout = env.layout();
  const std::string path = dir + "/im3hrl_bench_checkpoint.h5";
  const engine::CheckpointIdentity identity{"bench", engine::BuildFingerprint(), "CURIOUS", 0, ""};
  engine::TrialCheckpoint checkpoint;
  checkpoint.progress.next_epoch = 1;
  const auto write_start = std::chrono::steady_clock::now();
  engine::WriteTrialCheckpoint(path, identity, checkpoint, &agent);
  const double write_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  // The checkpoint file and its episode blocks (files of their own beside it).
  double size_bytes = static_cast<double>(std::filesystem::file_size(path));
  for (const auto& entry :
       std::filesystem::directory_iterator(dir + "/im3hrl_bench_checkpoint.store")) {
    size_bytes += static_cast<double>(entry.file_size());
  }
  const double size_gib = size_bytes / (1 << 30);
  // What a resume does first: every digest checked, in a forked child (engine::CheckpointRefusal).
  const auto verify_start = std::chrono::steady_clock::now();
  const std::string refusal = engine::CheckpointRefusal(path, identity);
  const double verify_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - verify_start).count();
  if (!refusal.empty()) std::fprintf(stderr, "the checkpoint is refused: %s\n", refusal.c_str());
  algorithms::agents::CuriousAgent loaded(config, {env, schedule, 0});
  const auto read_start = std::chrono::steady_clock::now();
  engine::ReadTrialCheckpoint(path, identity, &loaded);
  const double read_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  const bool same =
      loaded.replay().store().allocated_bytes() == agent.replay().store().allocated_bytes();
  // The next checkpoint after one paper epoch of new episodes (950, evicting as many): only the
  // episode blocks they changed are written again (algorithms/replay/episode_store.h).
  const int64_t blocks_before = agent.replay().store().external_blocks_written();
  engine::Episode next = base;
  for (int i = 0; i < 950; ++i) {
    next.index = stored + i;
    next.module = i % layout.num_modules();
    agent.Store(next);
  }
  agent.EndRolloutCall();
  const auto again_start = std::chrono::steady_clock::now();
  engine::WriteTrialCheckpoint(path, identity, checkpoint, &agent);
  const double again_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - again_start).count();
  const int64_t blocks_again = agent.replay().store().external_blocks_written() - blocks_before;
  std::filesystem::remove(path);
  std::filesystem::remove_all(dir + "/im3hrl_bench_checkpoint.store");
  std::printf(
      "checkpoint in %s: %.3f GiB written in %.1f s (%.0f MB/s), its digests checked in %.1f s "
      "(%s), read back in %.1f s; the loaded replay's store is as large: %s\n",
      dir.c_str(), size_gib, write_s, size_gib * 1073.741824 / write_s, verify_s,
      refusal.empty() ? "intact" : "REFUSED", read_s, same ? "yes" : "NO");
  std::printf(
      "the next checkpoint, after 950 more episodes: %lld of %lld episode blocks written again, "
      "%.2f s\n",
      static_cast<long long>(blocks_again), static_cast<long long>(blocks_before), again_s);
  std::printf("BENCH checkpoint_next_write ours=%.2f reference=- ratio=- unit=s\n", again_s);
  std::printf("BENCH checkpoint_write ours=%.1f reference=- ratio=- unit=s\n", write_s);
  std::printf("BENCH checkpoint_size ours=%.3f reference=- ratio=- unit=GiB\n", size_gib);
  std::printf("BENCH checkpoint_verify ours=%.1f reference=- ratio=- unit=s\n", verify_s);
  return same && refusal.empty() ? 0 : 1;
}

}  // namespace

int BenchMemoryCommand(const BenchMemoryArgs& args) {
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  engine::ScheduleConfig schedule;  // the paper's: 19 workers, batch 256 each
  schedule.updates = args.updates;
  algorithms::agents::CuriousConfig config;
  config.replay.buffer_transitions = args.buffer_transitions;
  const long before_kib = StatusKib("VmRSS");
  algorithms::agents::CuriousAgent agent(config, {env, schedule, 0});

  // One real episode; copies of it whose achieved goals move for one buffer's modules only.
  algorithms::agents::RandomAgent random(algorithms::agents::RandomAgentConfig{}, env.layout());
  engine::Episode base;
  engine::RunEpisode(env, random, 0, engine::ActMode::kExplore, 0, "bench", 0, 0, base);
  const engine::EnvLayout& layout = env.layout();
  const int buffers = agent.replay().num_buffers();
  const int per_buffer = std::max(1, args.buffer_transitions / layout.episode_steps);
  const auto start = std::chrono::steady_clock::now();
  int stored = 0;
  for (int b = 0; b < buffers; ++b) {
    engine::Episode episode = base;
    // Freeze every achieved goal, then move the first module of buffer b.
    for (int t = 1; t <= layout.episode_steps; ++t) {
      std::copy(base.ag.begin(), base.ag.begin() + layout.ag_dim,
                episode.ag.begin() + static_cast<size_t>(t) * layout.ag_dim);
    }
    int module = 0;
    while (agent.replay().buffer_of(module) != b) ++module;
    episode.ag[static_cast<size_t>(layout.episode_steps) * layout.ag_dim +
               layout.modules[module].ag_offset] += 0.1f;
    episode.module = module;
    for (int i = 0; i < per_buffer; ++i, ++stored) {
      episode.index = stored;
      agent.Store(episode);
    }
  }
  agent.EndRolloutCall();
  const double fill_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<float> metrics;
  const auto train_start = std::chrono::steady_clock::now();
  agent.TrainCycle(metrics);
  const double update_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - train_start).count() /
      std::max(1, args.updates);
  const long peak_kib = StatusKib("VmHWM");
  const double replay_gib =
      static_cast<double>(agent.replay().store().allocated_bytes()) / (1 << 30);
  std::printf("im3hrl bench memory — one CURIOUS trial, 8-module env, %d transitions per buffer\n",
              args.buffer_transitions);
  std::printf(
      "module buffers %d (distractors share one) x %d episodes, all distinct: %d stored "
      "in %.1f s\n",
      buffers, per_buffer, stored, fill_s);
  std::printf(
      "replay store %.3f GiB; process peak RSS %.3f GiB (%.3f GiB before the agent); "
      "one update at 19 x 256: %.0f ms\n",
      replay_gib, peak_kib / 1048576.0, before_kib / 1048576.0, update_ms);
  std::printf("BENCH trial_peak_rss ours=%.3f reference=- ratio=- unit=GiB\n",
              peak_kib / 1048576.0);
  std::printf("BENCH replay_store ours=%.3f reference=- ratio=- unit=GiB\n", replay_gib);
  std::printf("BENCH paper_update ours=%.1f reference=- ratio=- unit=ms\n", update_ms);
  if (args.checkpoint_dir.empty()) return 0;

  if (args.checkpoint_dir.empty()) return 0;
  return CheckpointFigures(args.checkpoint_dir, agent, config, env, schedule, base, stored);
}

}  // namespace im3hrl::experiments
