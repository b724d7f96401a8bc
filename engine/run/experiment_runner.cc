#include "engine/run/experiment_runner.h"

#include <hdf5.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <new>
#include <optional>
#include <sstream>
#include <thread>
#include <variant>

#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/parallel_for.h"
#include "engine/core/team.h"
#include "engine/results/output_lock.h"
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

}  // namespace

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

namespace {

// One run of an experiment: the trials on their threads, their rows through a queue into the
// result file on this thread, then the file finished. The steps below, in this order.
class ExperimentRun {
 public:
  ExperimentRun(const ExperimentSpec& spec, const Registry& registry, const RunOptions& options)
      : spec_(spec),
        registry_(registry),
        options_(options),
        effective_spec_(spec.EffectiveToml()),
        writes_(options.team == nullptr || options.team->rank() == 0),
        log_(options.log ? *options.log : null_stream_) {}

  void Plan();
  void Lock();
  void CheckCheckpoints();
  void FindCheckpoints();
  void OpenFile();
  void RunTrialsAndWriteRows();
  RunSummary Finish();

 private:
  CheckpointIdentity IdentityOf(size_t i) const {
    return CheckpointIdentity{effective_spec_, BuildFingerprint(), layouts_[i].method,
                              layouts_[i].seed, options_.nn_backends};
  }
  Provenance MakeProvenance() const;
  void TrialThread();
  TrialOutcome RunOne(int i);
  void Write(Message& message, std::string& event, bool& force);
  std::string Describe(int i) const {
    return layouts_[i].method + "/seed_" + std::to_string(layouts_[i].seed);
  }

  const ExperimentSpec& spec_;
  const Registry& registry_;
  const RunOptions& options_;
  const std::string effective_spec_;
  const bool writes_;  // in MPI's data-parallel mode only rank 0 writes the rows every rank has
  std::ostringstream null_stream_;
  std::ostream& log_;
  std::vector<Trial> trials_;
  std::vector<TrialLayout> layouts_;
  std::vector<char> has_checkpoint_;
  std::vector<int> resume_epoch_;
  std::optional<OutputLock> lock_;  // outlives writer_
  std::optional<ResultWriter> writer_;
  MessageQueue queue_;
  std::atomic<int> next_trial_{0};
  std::atomic<bool> write_failed_{false};
  std::vector<TrialOutcome> outcomes_;
  std::vector<int64_t> episodes_done_;
  int trials_done_ = 0;
  std::string write_error_;
};

// The shard's trials and their layouts.
void ExperimentRun::Plan() {
  IM3HRL_DEMAND(options_.shard_count >= 1 && options_.shard_index >= 0 &&
                    options_.shard_index < options_.shard_count,
                "shard " << options_.shard_index << " of " << options_.shard_count);
  IM3HRL_DEMAND(
      options_.team == nullptr || options_.threads == 1,
      "MPI's data-parallel mode runs one trial at a time (--threads 1), not " << options_.threads);
  trials_ = ShardTrials(spec_, options_.shard_index, options_.shard_count);
  const std::vector<TrialLayout> all = TrialLayouts(spec_, registry_);
  for (size_t t = options_.shard_index; t < all.size(); t += options_.shard_count) {
    layouts_.push_back(all[t]);
  }
  if (trials_.empty()) {
    throw InputError("shard " + ShardName(options_.shard_index, options_.shard_count) +
                     " has no trials: the spec has only " +
                     std::to_string(ExpandTrials(spec_).size()));
  }
  has_checkpoint_.assign(trials_.size(), 0);
  resume_epoch_.assign(trials_.size(), 0);
  outcomes_.resize(trials_.size());
  episodes_done_.assign(trials_.size(), 0);
}

// The result file's lock, before any checkpoint is read: another run writing the same file
// may be replacing them.
void ExperimentRun::Lock() {
  if (writes_) lock_.emplace(options_.out_path, "im3hrl run");
}

void ExperimentRun::CheckCheckpoints() {
  if (options_.checkpoint_every <= 0) return;
#ifndef H5_HAVE_THREADSAFE
  // Trials' threads write their checkpoints while the writer thread appends to the result.
  if (options_.threads > 1 && trials_.size() > 1) {
    throw InputError(
        "--checkpoint-every with --threads > 1 needs an HDF5 built thread-safe; "
        "this one is not: use --threads 1");
  }
#endif
  for (const MethodSpec& method : spec_.methods) {
    if (!registry_.Checkpointable(method.algorithm)) {
      throw InputError("--checkpoint-every: method " + method.name + " (algorithm " +
                       method.algorithm + ") cannot be checkpointed yet");
    }
  }
  // Refused before anything is written; made once the result file's lock is held.
  const std::string refusal = CheckpointDirRefusal(options_.out_path);
  if (!refusal.empty()) throw InputError(refusal);
}

// --resume: which trials have a checkpoint of this run to continue from.
void ExperimentRun::FindCheckpoints() {
  if (!options_.resume) return;
  const std::string refusal = CheckpointDirRefusal(options_.out_path);
  if (!refusal.empty()) throw InputError(refusal);
  for (size_t i = 0; i < trials_.size(); ++i) {
    const std::string path = CheckpointPath(options_.out_path, static_cast<int>(i));
    if (!std::filesystem::exists(path)) continue;
    const std::string refusal = CheckpointRefusal(path, IdentityOf(i));
    if (!refusal.empty()) throw InputError(refusal);
    has_checkpoint_[i] = 1;
    resume_epoch_[i] = CheckpointNextEpoch(path);
  }
}

Provenance ExperimentRun::MakeProvenance() const {
  Provenance provenance;
  provenance.spec = effective_spec_;
  provenance.spec_source = spec_.source_text;
  provenance.spec_path = spec_.path;
  for (const std::string& o : spec_.overrides) provenance.overrides += o + "\n";
  provenance.command_line = options_.command_line;
  provenance.nn_backends = options_.nn_backends;
  provenance.threads = options_.threads;
  provenance.trial_threads = options_.trial_threads;
  provenance.shard = ShardName(options_.shard_index, options_.shard_count);
  return provenance;
}

void ExperimentRun::OpenFile() {
  if (writes_) writer_.emplace(options_.out_path, MakeProvenance(), layouts_, &*lock_);
  if (writes_ && options_.checkpoint_every > 0) PrepareCheckpointDir(options_.out_path);
  if (writer_ && !writer_->moved_aside().empty()) {
    log_ << "note: an earlier unfinished " << writer_->part_path() << " was moved to "
         << writer_->moved_aside() << "\n";
  }
  if (options_.resume &&
      std::find(has_checkpoint_.begin(), has_checkpoint_.end(), 1) == has_checkpoint_.end()) {
    log_ << "note: --resume found no checkpoint in " << CheckpointDir(options_.out_path)
         << "/: every trial starts from the beginning\n";
  }
  for (size_t i = 0; i < trials_.size(); ++i) {
    if (!has_checkpoint_[i]) continue;
    log_ << Describe(static_cast<int>(i))
         << (resume_epoch_[i] < 0
                 ? ": finished before, its rows written again\n"
                 : ": resumed at epoch " + std::to_string(resume_epoch_[i]) + "\n");
  }
}

void ExperimentRun::TrialThread() {
  for (int i = next_trial_++; i < static_cast<int>(trials_.size()); i = next_trial_++) {
    queue_.Push({i, DoneMessage{RunOne(i)}});
  }
}

// Trial i from its start or its checkpoint; its rows go through the queue.
TrialOutcome ExperimentRun::RunOne(int i) {
  const Trial& trial = trials_[i];
  const MethodSpec& method = spec_.methods[trial.method];
  const auto start = std::chrono::steady_clock::now();
  // A resumed trial's time counts its earlier attempts up to their last checkpoint (the work
  // redone after it is counted once, in this attempt).
  double earlier_seconds = 0;
  auto elapsed = [&] {
    return earlier_seconds +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  TrialOutcome outcome;
  bool finished_before = false;
  try {
    const uint64_t seed = static_cast<uint64_t>(trial.seed);
    std::unique_ptr<ModularGoalEnv> env = registry_.MakeEnv(method.env_type, *method.env, seed);
    // One env per further thread of the trial: its episodes run on all of them at once.
    std::vector<std::unique_ptr<ModularGoalEnv>> lane_envs;
    std::vector<ModularGoalEnv*> more_envs;
    for (int t = 1; t < UsableThreads(options_.trial_threads); ++t) {
      lane_envs.push_back(registry_.MakeEnv(method.env_type, *method.env, seed));
      more_envs.push_back(lane_envs.back().get());
    }
    const AgentContext context{*env, method.schedule, seed, options_.trial_threads, options_.team};
    std::unique_ptr<Agent> agent = registry_.MakeAgent(method.algorithm, *method.params, context);
    const bool checkpoints = options_.checkpoint_every > 0;
    QueueObserver observer(i, queue_, options_.stop, write_failed_, checkpoints);
    const std::string checkpoint_path = CheckpointPath(options_.out_path, i);
    TrialProgress progress;
    bool resumed = false;
    if (has_checkpoint_[i]) {
      const TrialCheckpoint c = ReadTrialCheckpoint(checkpoint_path, IdentityOf(i), agent.get());
      observer.Replay(c.rows);
      progress = c.progress;
      resumed = true;
      finished_before = c.complete;
      if (finished_before) outcome.wall_seconds = c.wall_seconds;
      earlier_seconds = c.wall_seconds;
    }
    if (!finished_before) {
      FileCheckpointer checkpointer(options_.checkpoint_every, checkpoint_path, IdentityOf(i),
                                    observer, elapsed);
      RunTrial(*env, *agent, method.schedule, seed, observer,
               checkpoints && writes_ ? &checkpointer : nullptr, resumed ? &progress : nullptr,
               {more_envs, options_.team});
      if (checkpoints && writes_) {
        TrialCheckpoint done;
        done.complete = true;
        done.rows = observer.rows();
        done.wall_seconds = elapsed();
        WriteTrialCheckpoint(checkpoint_path, IdentityOf(i), done, nullptr);
      }
    }
    outcome.status = Status::kComplete;
  } catch (const std::bad_alloc&) {
    outcome.status = Status::kFailed;
    outcome.error = "out of memory";
  } catch (const std::exception& e) {
    outcome.status = Status::kFailed;
    outcome.error = e.what();
  }
  if (!finished_before) outcome.wall_seconds = elapsed();
  return outcome;
}

// One message into the file (or the progress counters); `event` is what progress shows.
void ExperimentRun::Write(Message& message, std::string& event, bool& force) {
  const bool write = write_error_.empty() && writer_;
  if (auto* eval = std::get_if<EvalMessage>(&message.payload)) {
    if (write) writer_->AppendEvaluation(message.trial, eval->row);
    event = Describe(message.trial) + " epoch " + std::to_string(eval->row.epoch) + ": " +
            FormatSuccess(eval->row);
  } else if (auto* curriculum = std::get_if<CurriculumMessage>(&message.payload)) {
    if (write) writer_->AppendCurriculum(message.trial, curriculum->episode, curriculum->state);
  } else if (auto* train = std::get_if<TrainMessage>(&message.payload)) {
    if (write) writer_->AppendTrain(message.trial, train->episode, train->metrics);
  } else if (auto* cycle = std::get_if<CycleMessage>(&message.payload)) {
    episodes_done_[message.trial] = cycle->episodes_done;
  } else if (auto* done = std::get_if<DoneMessage>(&message.payload)) {
    outcomes_[message.trial] = done->outcome;
    ++trials_done_;
    force = true;
    event = Describe(message.trial) + " " + StatusName(done->outcome.status) +
            (done->outcome.error.empty() ? "" : ": " + done->outcome.error);
  }
}

// The trials on their threads; this thread writes their rows as they come, flushing at most once
// a second, until every trial is done.
void ExperimentRun::RunTrialsAndWriteRows() {
  int64_t total_episodes = 0;
  for (const Trial& t : trials_)
    total_episodes += TotalTrainingEpisodes(spec_.methods[t.method].schedule);
  Progress progress(log_, options_.live_progress, total_episodes, static_cast<int>(trials_.size()));
  const int thread_count = std::max(1, std::min<int>(options_.threads, trials_.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < thread_count; ++t) threads.emplace_back([this] { TrialThread(); });
  auto last_flush = std::chrono::steady_clock::now();
  auto done_total = [&] {
    int64_t total = 0;
    for (int64_t e : episodes_done_) total += e;
    return total;
  };
  while (trials_done_ < static_cast<int>(trials_.size())) {
    std::deque<Message> messages = queue_.Take(std::chrono::milliseconds(500));
    std::string event;
    bool force = false;
    for (Message& message : messages) {
      try {
        Write(message, event, force);
      } catch (const std::exception& e) {
        write_error_ = e.what();  // keep draining so the trial threads can finish
        write_failed_ = true;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (writer_ && write_error_.empty() && now - last_flush >= std::chrono::seconds(1)) {
      try {
        writer_->Flush();
      } catch (const std::exception& e) {
        write_error_ = e.what();
        write_failed_ = true;
      }
      last_flush = now;
    }
    if (!event.empty() || force) progress.Update(done_total(), trials_done_, event, force);
  }
  for (std::thread& t : threads) t.join();
  progress.Finish(done_total(), trials_done_);
}

// The file's final statuses (complete only if every trial and the file itself are), and the
// checkpoints of a complete result removed.
RunSummary ExperimentRun::Finish() {
  if (!write_error_.empty()) {
    write_error_ = "writing " + writer_->part_path() + " failed: " + write_error_;
    // The trials stopped because of it: say so rather than "interrupted".
    for (TrialOutcome& outcome : outcomes_) {
      if (outcome.status != Status::kComplete) outcome.error = "stopped: the result file failed";
    }
  }
  RunSummary summary;
  summary.outcomes = outcomes_;
  std::string run_error = write_error_;
  summary.complete = write_error_.empty();
  for (size_t i = 0; i < outcomes_.size(); ++i) {
    if (outcomes_[i].status == Status::kComplete) continue;
    summary.complete = false;
    if (run_error.empty()) run_error = Describe(static_cast<int>(i)) + ": " + outcomes_[i].error;
  }
  try {
    if (writer_) writer_->Finish(outcomes_, summary.complete, run_error);
  } catch (const std::exception& e) {
    if (run_error.empty()) throw;
    // The first failure is the one to report (a trial's, or the file's own); finishing usually
    // fails for the same reason (a full disk fails checkpoints and the result file alike).
    throw std::runtime_error(run_error + "; finishing the file failed too: " + e.what());
  }
  if (writer_) summary.path = summary.complete ? options_.out_path : writer_->part_path();
  if (writes_ && summary.complete && options_.checkpoint_every + (options_.resume ? 1 : 0) > 0) {
    // The result is complete: its checkpoints are of no further use.
    const std::string kept = RemoveCheckpointDir(options_.out_path);
    if (!kept.empty()) log_ << "note: " << kept << " kept: it holds files im3hrl did not write\n";
  }
  if (writes_ && summary.complete) {
    // Earlier unfinished attempts are kept (they may be all that is left of another spec's
    // run): say so, rather than let them pile up unnoticed.
    std::string earlier;
    for (int k = 1;
         k < 1000 && std::filesystem::exists(writer_->part_path() + "." + std::to_string(k)); ++k) {
      earlier += (earlier.empty() ? "" : ", ") + writer_->part_path() + "." + std::to_string(k);
    }
    if (!earlier.empty()) {
      log_ << "note: earlier unfinished files kept beside it: " << earlier
           << " (remove them when no longer needed)\n";
    }
  }
  summary.error = run_error;
  return summary;
}

}  // namespace

RunSummary RunExperiment(const ExperimentSpec& spec, const Registry& registry,
                         const RunOptions& options) {
  ExperimentRun run(spec, registry, options);
  run.Plan();
  run.Lock();
  run.CheckCheckpoints();
  run.FindCheckpoints();
  run.OpenFile();
  run.RunTrialsAndWriteRows();
  return run.Finish();
}

}  // namespace im3hrl::engine
