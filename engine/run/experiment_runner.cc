#include "engine/run/experiment_runner.h"

#include <hdf5.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <variant>

#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/parallel_for.h"
#include "engine/core/team.h"
#include "engine/run/progress.h"
#include "engine/run/trial_checkpoint.h"
#include "engine/run/trial_runner.h"
#include "engine/spec/registry.h"
#include "engine/spec/spec.h"

namespace im3hrl::engine {
namespace {

struct EvalMessage {
  EvaluationRow row;
};
struct CurriculumMessage {
  int64_t episode;
  CurriculumState state;
};
struct TrainMessage {
  int64_t episode;
  std::vector<float> metrics;
};
struct CycleMessage {
  int64_t episodes_done;
};
struct DoneMessage {
  TrialOutcome outcome;
};
using Payload =
    std::variant<EvalMessage, CurriculumMessage, TrainMessage, CycleMessage, DoneMessage>;
struct Message {
  int trial;
  Payload payload;
};

// Producer side shared by the trial threads; the writer thread drains it.
class MessageQueue {
 public:
  void Push(Message message) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.push_back(std::move(message));
    }
    ready_.notify_one();
  }
  // Waits up to `timeout` for messages and takes them all.
  std::deque<Message> Take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return !messages_.empty(); });
    std::deque<Message> taken;
    taken.swap(messages_);
    return taken;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Message> messages_;
};

// Hands a trial's rows to the writer thread; with checkpoints on, also keeps them (a checkpoint
// holds every row so far, for the resumed run to write again).
class QueueObserver final : public TrialObserver {
 public:
  QueueObserver(int trial, MessageQueue& queue, const std::atomic<bool>* stop,
                const std::atomic<bool>& write_failed, bool keep_rows)
      : trial_(trial),
        queue_(queue),
        stop_(stop),
        write_failed_(write_failed),
        keep_rows_(keep_rows) {}
  void OnEvaluation(const EvaluationRow& row) override {
    if (keep_rows_) rows_.evaluations.push_back(row);
    queue_.Push({trial_, EvalMessage{row}});
  }
  void OnCurriculum(int64_t episode, const CurriculumState& state) override {
    if (keep_rows_) rows_.curriculum.emplace_back(episode, state);
    queue_.Push({trial_, CurriculumMessage{episode, state}});
  }
  void OnTrain(int64_t episode, const std::vector<float>& metrics) override {
    if (keep_rows_) rows_.train.emplace_back(episode, metrics);
    queue_.Push({trial_, TrainMessage{episode, metrics}});
  }
  // A checkpoint's rows, written again (in series order: each series is its own dataset).
  void Replay(const TrialRows& rows) {
    for (const EvaluationRow& r : rows.evaluations) OnEvaluation(r);
    for (const auto& [episode, state] : rows.curriculum) OnCurriculum(episode, state);
    for (const auto& [episode, metrics] : rows.train) OnTrain(episode, metrics);
  }
  const TrialRows& rows() const { return rows_; }
  void OnCycle(int64_t episodes_done) override {
    queue_.Push({trial_, CycleMessage{episodes_done}});
  }
  // An interrupt, or a result file that can no longer be written: trials would burn CPU for
  // nothing.
  bool StopRequested() const override {
    return (stop_ != nullptr && stop_->load()) || write_failed_.load();
  }

 private:
  int trial_;
  MessageQueue& queue_;
  const std::atomic<bool>* stop_;
  const std::atomic<bool>& write_failed_;
  bool keep_rows_;
  TrialRows rows_;
};

class FileCheckpointer final : public TrialCheckpointer {
 public:
  // `clock` gives the trial's wall seconds so far, earlier attempts' included.
  FileCheckpointer(int every, std::string path, CheckpointIdentity identity,
                   const QueueObserver& observer, std::function<double()> clock)
      : every_(every),
        path_(std::move(path)),
        identity_(std::move(identity)),
        observer_(observer),
        clock_(std::move(clock)) {}
  int every_epochs() const override { return every_; }
  void Save(const TrialProgress& progress, Agent& agent) override {
    TrialCheckpoint checkpoint;
    checkpoint.progress = progress;
    checkpoint.rows = observer_.rows();
    checkpoint.wall_seconds = clock_();
    WriteTrialCheckpoint(path_, identity_, checkpoint, &agent);
  }

 private:
  int every_;
  std::string path_;
  CheckpointIdentity identity_;
  const QueueObserver& observer_;
  std::function<double()> clock_;
};

std::string FormatSuccess(const EvaluationRow& row) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "success %.3f", row.success_achievable);
  return buffer;
}

std::string CheckpointPath(const std::string& out_path, int trial) {
  return CheckpointDir(out_path) + "/trial_" + std::to_string(trial) + ".h5";
}

}  // namespace

std::string CheckpointDir(const std::string& out_path) { return out_path + ".ckpt"; }

int DefaultCheckpointEvery(const ExperimentSpec& spec, const Registry& registry) {
  int epochs = 0;
  for (const MethodSpec& method : spec.methods) epochs = std::max(epochs, method.schedule.epochs);
  if (epochs < kLongSpecEpochs) return 0;
  for (const MethodSpec& method : spec.methods) {
    if (!registry.Checkpointable(method.algorithm)) return 0;
  }
  return kDefaultCheckpointEvery;
}

std::vector<Trial> ShardTrials(const ExperimentSpec& spec, int index, int count) {
  const std::vector<Trial> all = ExpandTrials(spec);
  std::vector<Trial> shard;
  for (size_t t = static_cast<size_t>(index); t < all.size(); t += static_cast<size_t>(count)) {
    shard.push_back(all[t]);
  }
  return shard;
}

std::string ShardName(int index, int count) {
  return count == 1 ? "" : std::to_string(index) + "/" + std::to_string(count);
}

std::vector<TrialLayout> TrialLayouts(const ExperimentSpec& spec, const Registry& registry) {
  std::vector<EnvLayout> env_layouts;
  for (const MethodSpec& method : spec.methods) {
    env_layouts.push_back(registry.MakeEnv(method.env_type, *method.env, 0)->layout());
  }
  std::vector<TrialLayout> layouts;
  for (const Trial& trial : ExpandTrials(spec)) {
    const MethodSpec& method = spec.methods[trial.method];
    TrialLayout layout;
    layout.method = method.name;
    layout.algorithm = method.algorithm;
    layout.env_type = method.env_type;
    layout.seed = trial.seed;
    layout.modules = env_layouts[trial.method].modules;
    layout.train_metrics =
        registry.TrainMetricNames(method.algorithm, *method.params, env_layouts[trial.method]);
    layouts.push_back(std::move(layout));
  }
  return layouts;
}

RunSummary RunExperiment(const ExperimentSpec& spec, const Registry& registry,
                         const RunOptions& options) {
  IM3HRL_DEMAND(options.shard_count >= 1 && options.shard_index >= 0 &&
                    options.shard_index < options.shard_count,
                "shard " << options.shard_index << " of " << options.shard_count);
  IM3HRL_DEMAND(
      options.team == nullptr || options.threads == 1,
      "MPI's data-parallel mode runs one trial at a time (--threads 1), not " << options.threads);
  const std::vector<Trial> trials = ShardTrials(spec, options.shard_index, options.shard_count);
  std::vector<TrialLayout> layouts;
  {
    const std::vector<TrialLayout> all = TrialLayouts(spec, registry);
    for (size_t t = options.shard_index; t < all.size(); t += options.shard_count) {
      layouts.push_back(all[t]);
    }
  }
  if (trials.empty()) {
    throw InputError("shard " + ShardName(options.shard_index, options.shard_count) +
                     " has no trials: the spec has only " +
                     std::to_string(ExpandTrials(spec).size()));
  }
  Provenance provenance;
  provenance.spec = spec.EffectiveToml();
  provenance.spec_source = spec.source_text;
  provenance.spec_path = spec.path;
  for (const std::string& o : spec.overrides) provenance.overrides += o + "\n";
  provenance.command_line = options.command_line;
  provenance.nn_backends = options.nn_backends;
  provenance.threads = options.threads;
  provenance.trial_threads = options.trial_threads;
  provenance.shard = ShardName(options.shard_index, options.shard_count);

  const std::string effective_spec = spec.EffectiveToml();
  auto identity_of = [&](size_t i) {
    return CheckpointIdentity{effective_spec, BuildFingerprint(), layouts[i].method,
                              layouts[i].seed, options.nn_backends};
  };
  if (options.checkpoint_every > 0) {
#ifndef H5_HAVE_THREADSAFE
    // Trials' threads write their checkpoints while the writer thread appends to the result.
    if (options.threads > 1 && trials.size() > 1) {
      throw InputError(
          "--checkpoint-every with --threads > 1 needs an HDF5 built thread-safe; "
          "this one is not: use --threads 1");
    }
#endif
    for (const MethodSpec& method : spec.methods) {
      if (!registry.Checkpointable(method.algorithm)) {
        throw InputError("--checkpoint-every: method " + method.name + " (algorithm " +
                         method.algorithm + ") cannot be checkpointed yet");
      }
    }
    std::filesystem::create_directories(CheckpointDir(options.out_path));
  }
  std::vector<char> has_checkpoint(trials.size(), 0);
  std::vector<int> resume_epoch(trials.size(), 0);
  if (options.resume) {
    for (size_t i = 0; i < trials.size(); ++i) {
      const std::string path = CheckpointPath(options.out_path, static_cast<int>(i));
      if (!std::filesystem::exists(path)) continue;
      const std::string mismatch = CheckpointMismatch(path, identity_of(i));
      if (!mismatch.empty()) throw InputError(path + ": cannot resume from it: " + mismatch);
      has_checkpoint[i] = 1;
      resume_epoch[i] = CheckpointNextEpoch(path);
    }
  }

  // In MPI's data-parallel mode every rank computes every row; rank 0 alone writes them.
  const bool writes = options.team == nullptr || options.team->rank() == 0;
  std::optional<ResultWriter> writer;
  if (writes) writer.emplace(options.out_path, provenance, layouts);
  std::ostringstream null_stream;
  std::ostream& log = options.log ? *options.log : null_stream;
  if (writer && !writer->moved_aside().empty()) {
    log << "note: an earlier unfinished " << writer->part_path() << " was moved to "
        << writer->moved_aside() << "\n";
  }
  for (size_t i = 0; i < trials.size(); ++i) {
    if (!has_checkpoint[i]) continue;
    log << layouts[i].method << "/seed_" << layouts[i].seed
        << (resume_epoch[i] < 0 ? ": finished before, its rows written again\n"
                                : ": resumed at epoch " + std::to_string(resume_epoch[i]) + "\n");
  }

  int64_t total_episodes = 0;
  for (const Trial& t : trials)
    total_episodes += TotalTrainingEpisodes(spec.methods[t.method].schedule);
  Progress progress(log, options.live_progress, total_episodes, static_cast<int>(trials.size()));

  MessageQueue queue;
  std::atomic<int> next_trial{0};
  std::atomic<bool> write_failed{false};
  auto worker = [&] {
    for (int i = next_trial++; i < static_cast<int>(trials.size()); i = next_trial++) {
      const Trial& trial = trials[i];
      const MethodSpec& method = spec.methods[trial.method];
      const auto start = std::chrono::steady_clock::now();
      // A resumed trial's time counts its earlier attempts up to their last checkpoint (the
      // work redone after it is counted once, in this attempt).
      double earlier_seconds = 0;
      auto elapsed = [&] {
        return earlier_seconds +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      TrialOutcome outcome;
      bool finished_before = false;
      try {
        const uint64_t seed = static_cast<uint64_t>(trial.seed);
        std::unique_ptr<ModularGoalEnv> env = registry.MakeEnv(method.env_type, *method.env, seed);
        // One env per further thread of the trial: its episodes run on all of them at once.
        std::vector<std::unique_ptr<ModularGoalEnv>> lane_envs;
        std::vector<ModularGoalEnv*> more_envs;
        for (int t = 1; t < UsableThreads(options.trial_threads); ++t) {
          lane_envs.push_back(registry.MakeEnv(method.env_type, *method.env, seed));
          more_envs.push_back(lane_envs.back().get());
        }
        const AgentContext context{*env, method.schedule, seed, options.trial_threads,
                                   options.team};
        std::unique_ptr<Agent> agent =
            registry.MakeAgent(method.algorithm, *method.params, context);
        const bool checkpoints = options.checkpoint_every > 0;
        QueueObserver observer(i, queue, options.stop, write_failed, checkpoints);
        const std::string checkpoint_path = CheckpointPath(options.out_path, i);
        TrialProgress progress;
        bool resumed = false;
        if (has_checkpoint[i]) {
          const TrialCheckpoint c =
              ReadTrialCheckpoint(checkpoint_path, identity_of(i), agent.get());
          observer.Replay(c.rows);
          progress = c.progress;
          resumed = true;
          finished_before = c.complete;
          if (finished_before) outcome.wall_seconds = c.wall_seconds;
          earlier_seconds = c.wall_seconds;
        }
        if (!finished_before) {
          FileCheckpointer checkpointer(options.checkpoint_every, checkpoint_path, identity_of(i),
                                        observer, elapsed);
          RunTrial(*env, *agent, method.schedule, seed, observer,
                   checkpoints && writes ? &checkpointer : nullptr, resumed ? &progress : nullptr,
                   {more_envs, options.team});
          if (checkpoints && writes) {
            TrialCheckpoint done;
            done.complete = true;
            done.rows = observer.rows();
            done.wall_seconds = elapsed();
            WriteTrialCheckpoint(checkpoint_path, identity_of(i), done, nullptr);
          }
        }
        outcome.status = "complete";
      } catch (const std::exception& e) {
        outcome.status = "failed";
        outcome.error = e.what();
      }
      if (!finished_before) outcome.wall_seconds = elapsed();
      queue.Push({i, DoneMessage{outcome}});
    }
  };
  const int thread_count = std::max(1, std::min<int>(options.threads, trials.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < thread_count; ++t) threads.emplace_back(worker);

  std::vector<TrialOutcome> outcomes(trials.size());
  std::vector<int64_t> episodes_done(trials.size(), 0);
  int trials_done = 0;
  auto last_flush = std::chrono::steady_clock::now();
  std::string write_error;
  while (trials_done < static_cast<int>(trials.size())) {
    std::deque<Message> messages = queue.Take(std::chrono::milliseconds(500));
    std::string event;
    bool force = false;
    for (Message& message : messages) {
      const TrialLayout& layout = layouts[message.trial];
      try {
        if (auto* eval = std::get_if<EvalMessage>(&message.payload)) {
          if (write_error.empty() && writer) writer->AppendEvaluation(message.trial, eval->row);
          event = layout.method + "/seed_" + std::to_string(layout.seed) + " epoch " +
                  std::to_string(eval->row.epoch) + ": " + FormatSuccess(eval->row);
        } else if (auto* curriculum = std::get_if<CurriculumMessage>(&message.payload)) {
          if (write_error.empty() && writer) {
            writer->AppendCurriculum(message.trial, curriculum->episode, curriculum->state);
          }
        } else if (auto* train = std::get_if<TrainMessage>(&message.payload)) {
          if (write_error.empty() && writer) {
            writer->AppendTrain(message.trial, train->episode, train->metrics);
          }
        } else if (auto* cycle = std::get_if<CycleMessage>(&message.payload)) {
          episodes_done[message.trial] = cycle->episodes_done;
        } else if (auto* done = std::get_if<DoneMessage>(&message.payload)) {
          outcomes[message.trial] = done->outcome;
          ++trials_done;
          force = true;
          event = layout.method + "/seed_" + std::to_string(layout.seed) + " " +
                  done->outcome.status +
                  (done->outcome.error.empty() ? "" : ": " + done->outcome.error);
        }
      } catch (const std::exception& e) {
        write_error = e.what();  // keep draining so the trial threads can finish
        write_failed = true;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (writer && write_error.empty() && now - last_flush >= std::chrono::seconds(1)) {
      try {
        writer->Flush();
      } catch (const std::exception& e) {
        write_error = e.what();
        write_failed = true;
      }
      last_flush = now;
    }
    if (!event.empty() || force) {
      int64_t done_total = 0;
      for (int64_t e : episodes_done) done_total += e;
      progress.Update(done_total, trials_done, event, force);
    }
  }
  for (std::thread& t : threads) t.join();

  int64_t done_total = 0;
  for (int64_t e : episodes_done) done_total += e;
  progress.Finish(done_total, trials_done);

  if (!write_error.empty()) {
    write_error = "writing " + writer->part_path() + " failed: " + write_error;
    // The trials stopped because of it: say so rather than "interrupted".
    for (TrialOutcome& outcome : outcomes) {
      if (outcome.status != "complete") outcome.error = "stopped: the result file failed";
    }
  }
  RunSummary summary;
  summary.outcomes = outcomes;
  std::string run_error = write_error;
  summary.complete = write_error.empty();
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (outcomes[i].status != "complete") {
      summary.complete = false;
      if (run_error.empty()) {
        run_error = layouts[i].method + "/seed_" + std::to_string(layouts[i].seed) + ": " +
                    outcomes[i].error;
      }
    }
  }
  try {
    if (writer) writer->Finish(outcomes, summary.complete, run_error);
  } catch (const std::exception& e) {
    if (run_error.empty()) throw;
    // The first failure is the one to report (a trial's, or the file's own); finishing usually
    // fails for the same reason (a full disk fails checkpoints and the result file alike).
    throw std::runtime_error(run_error + "; finishing the file failed too: " + e.what());
  }
  if (writer) summary.path = summary.complete ? options.out_path : writer->part_path();
  if (writes && summary.complete && options.checkpoint_every + (options.resume ? 1 : 0) > 0) {
    std::error_code ignored;  // the result is complete: its checkpoints are of no further use
    std::filesystem::remove_all(CheckpointDir(options.out_path), ignored);
  }
  summary.error = run_error;
  return summary;
}

}  // namespace im3hrl::engine
