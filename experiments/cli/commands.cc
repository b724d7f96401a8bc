#include "experiments/cli/commands.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <thread>

#include "algorithms/nn/gemm_config.h"
#include "engine/core/build_info.h"
#include "engine/core/check.h"
#include "engine/core/parallel_for.h"
#include "engine/core/team.h"
#include "engine/results/final_evaluation.h"
#include "engine/results/result_merge.h"
#include "engine/results/result_reader.h"
#include "engine/results/result_reuse.h"
#include "engine/results/result_schema.h"
#include "engine/results/result_writer.h"
#include "engine/run/experiment_runner.h"
#include "engine/run/trial_runner.h"
#include "engine/spec/spec.h"
#include "experiments/cli/command_line.h"
#include "experiments/cli/registry.h"
#include "experiments/cli/run_checks.h"

namespace im3hrl::experiments {
namespace {

std::atomic<bool> g_stop_requested{false};

extern "C" void HandleInterrupt(int /*signal*/) {
  g_stop_requested.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
}

bool LiveTerminal() {
  if (!isatty(STDERR_FILENO)) return false;
  const char* term = std::getenv("TERM");
  if (term != nullptr && std::string(term) == "dumb") return false;
  return std::getenv("CI") == nullptr;
}

void MakeParentDirectories(const std::string& path) {
  for (size_t pos = path.find('/', 1); pos != std::string::npos; pos = path.find('/', pos + 1)) {
    mkdir(path.substr(0, pos).c_str(), 0755);
  }
}

// What stands at `path`: "" if nothing, else why it is not a plain file ("a directory").
bool Occupied(const std::string& path, std::string& not_a_file) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    not_a_file = errno == ENOENT ? "" : std::strerror(errno);
    return errno != ENOENT;
  }
  not_a_file =
      S_ISREG(st.st_mode) ? "" : (S_ISDIR(st.st_mode) ? "a directory" : "not a regular file");
  return true;
}

// Decided before any work, so that no run is wasted and nothing but a result is replaced: only
// a regular file that is an im3hrl result may be replaced (with --force); anything else at
// --out (a directory, a device, the spec itself) is refused, as is a folder we cannot write.
// Returns "" if the run may go ahead, else the reason; sets `exists` for a replaceable result.
std::string CheckOutput(const std::string& out, bool force, bool& exists) {
  exists = false;
  std::string not_a_file;
  if (Occupied(out, not_a_file)) {
    if (!not_a_file.empty()) return out + " is " + not_a_file + "; --out must name a result file";
    engine::RunResults existing;
    try {
      existing = engine::ReadResultsIsolated(out);
    } catch (const engine::InputError& e) {
      return out + " exists and is not an im3hrl result file (" + std::string(e.what()) +
             "); refusing to replace it, even with --force";
    }
    exists = true;
    if (!force) {
      return out + " exists (an im3hrl result, status " + engine::StatusName(existing.status) +
             "); use --out for another file or --force to replace it";
    }
  }
  const std::string part = engine::PartPath(out);
  if (Occupied(part, not_a_file) && !not_a_file.empty()) {
    return part + " is " + not_a_file + "; it is where the run would write";
  }
  MakeParentDirectories(out);
  const std::string directory = engine::DirectoryOf(out);
  if (access(directory.c_str(), W_OK | X_OK) != 0) {
    return "cannot write in " + directory + ": " + std::strerror(errno);
  }
  return "";
}

// Reads a result file for inspect/evaluate; an unreadable one is reported on stderr.
bool ReadOrReport(const std::string& path, engine::RunResults& run) {
  try {
    run = engine::ReadResultsIsolated(path);
    return true;
  } catch (const engine::InputError& e) {
    std::cerr << e.what() << "\n";
    return false;
  }
}

std::string FormatRate(float value) {
  if (std::isnan(value)) return "    -";
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "%5.3f", value);
  return buffer;
}

// "i/n" with 0 <= i < n; false (and `error`) otherwise.
bool ParseShard(const std::string& text, int& index, int& count, std::string& error) {
  index = 0;
  count = 1;
  if (text.empty()) return true;
  const size_t slash = text.find('/');
  auto number = [](const std::string& s, int& out) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    out = std::stoi(s);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), index) ||
      !number(text.substr(slash + 1), count) || count < 1 || index >= count) {
    error = "--shard " + text + ": expected i/n with 0 <= i < n (e.g. --shard 0/4)";
    return false;
  }
  return true;
}

}  // namespace

engine::ExperimentSpec LoadRunSpec(const RunArgs& args, const engine::Registry& registry) {
  engine::SpecOptions options;
  options.set = args.set;
  options.methods = args.methods;
  options.seeds = args.seeds;
  engine::ExperimentSpec spec = engine::LoadSpec(args.spec, options, registry);
  engine::PreflightSpec(spec, registry);
  return spec;
}

int CheckRunOutput(const RunArgs& args, const engine::ExperimentSpec& spec,
                   const std::string& shard, const std::string& out_path) {
  bool exists = false;
  // --reuse is checked first: a current result is kept whatever --force says.
  const std::string refusal =
      CheckOutput(out_path, args.force || args.reuse || args.reuse_any_build, exists);
  if (args.reuse && exists && engine::IsCurrentResult(out_path, spec.EffectiveToml(), shard)) {
    if (!args.quiet) {
      std::cerr << out_path << " is up to date (complete, same build and spec); not rerun\n";
    }
    return kExitOk;
  }
  if (args.reuse_any_build && exists) {
    const std::string build = engine::CompleteResultOfSpec(out_path, spec.EffectiveToml(), shard);
    if (!build.empty()) {
      if (!args.quiet) {
        std::cerr << out_path << " is complete from the same spec (written by " << build
                  << "); not rerun\n";
      }
      return kExitOk;
    }
  }
  if (!refusal.empty()) {
    std::cerr << refusal << "\n";
    return kExitBadInput;
  }
  if (exists && !args.force) {
    std::cerr << out_path
              << " exists (an im3hrl result, not current); use --out for another file or "
              << "--force to replace it\n";
    return kExitBadInput;
  }
  return kGoOn;
}

std::vector<int32_t> GatherInt32(engine::Team& team, int32_t mine) {
  std::vector<char> all;
  std::vector<size_t> sizes;
  team.AllGather(&mine, sizeof(mine), all, sizes);
  std::vector<int32_t> values(team.size());
  std::memcpy(values.data(), all.data(), sizeof(int32_t) * values.size());
  return values;
}

int AgreeOnVerdict(engine::Team& team, int verdict) {
  for (const int32_t v : GatherInt32(team, verdict)) {
    if (v != kGoOn) return v;
  }
  return kGoOn;
}

int RunCommand(const RunArgs& args) {
  if (args.no_shared_memory && args.mpi != MpiMode::kData) {
    std::cerr << "--no-shared-memory is for --mpi data (how its ranks exchange gradients)\n";
    return kExitBadInput;
  }
  if (args.ranks_per_machine > 0 && (args.mpi != MpiMode::kData || args.no_shared_memory)) {
    std::cerr << "--ranks-per-machine " << args.ranks_per_machine
              << " is for --mpi data with shared memory (which ranks share it)\n";
    return kExitBadInput;
  }
  if (args.mpi != MpiMode::kNone) return RunMpiCommand(args);
  return RunCommandInTeam(args, nullptr);
}

namespace {

// Where and how the run goes: the output path (results/<name>[.shard-i-of-n].h5 by default),
// the checkpoint interval (long specs checkpoint by default), the threads, the progress log.
engine::RunOptions MakeRunOptions(const RunArgs& args, const engine::ExperimentSpec& spec,
                                  const engine::Registry& registry, engine::Team* team,
                                  int shard_index, int shard_count, int trials, bool quiet) {
  engine::RunOptions options;
  const std::string shard_suffix = shard_count == 1 ? ""
                                                    : ".shard-" + std::to_string(shard_index) +
                                                          "-of-" + std::to_string(shard_count);
  options.out_path =
      args.out.empty() ? "results/" + spec.experiment.name + shard_suffix + ".h5" : args.out;
  options.shard_index = shard_index;
  options.shard_count = shard_count;
  options.checkpoint_every = args.checkpoint_every >= 0
                                 ? args.checkpoint_every
                                 : engine::DefaultCheckpointEvery(spec, registry);
  options.resume = args.resume;
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  options.trial_threads = args.trial_threads;
  options.threads =
      args.threads > 0 ? args.threads : std::max(1, std::min(cores / args.trial_threads, trials));
  if (team != nullptr) options.threads = 1;  // the ranks go through the trials together
  options.team = team;
  options.command_line = args.command_line;
  options.nn_backends = algorithms::nn::OneDnnDescription();
  options.live_progress = !quiet && LiveTerminal();
  options.log = quiet ? nullptr : &std::cerr;
  options.stop = &g_stop_requested;
  return options;
}

// What the user reads at the end of a run; its exit code.
int ReportRun(const engine::RunSummary& summary, bool writes, bool quiet, engine::Team* team) {
  if (!summary.complete) {
    if (!writes) return kExitFailure;  // rank 0 reports it
    if (!summary.error.empty()) std::cerr << "error: " << summary.error << "\n";
    for (size_t i = 0; i < summary.outcomes.size(); ++i) {
      if (summary.outcomes[i].status != engine::Status::kComplete) {
        std::cerr << "trial " << i << " " << engine::StatusName(summary.outcomes[i].status) << ": "
                  << summary.outcomes[i].error << "\n";
      }
    }
    std::cerr << "run failed; partial results in " << summary.path << "\n";
    return kExitFailure;
  }
  if (!quiet) {
    std::cerr << "wrote " << summary.path << "\n";
    if (team != nullptr) {
      std::cerr << "MPI: rank 0 received " << team->bytes_received() << " bytes from "
                << team->size() - 1 << " other rank(s) and read " << team->shared_bytes_read()
                << " bytes they wrote to memory shared with it\n";
    }
  }
  return kExitOk;
}

}  // namespace

int RunCommandInTeam(const RunArgs& args, engine::Team* team) {
  // MPI's data-parallel mode: rank 0 checks the output and writes the file; the other ranks
  // compute alongside and follow rank 0's verdict on whether to run at all.
  const bool writes = team == nullptr || team->rank() == 0;
  const engine::Registry registry = BuildRegistry();
  int shard_index = 0, shard_count = 1;
  std::string shard_error;
  if (!ParseShard(args.shard, shard_index, shard_count, shard_error)) {
    std::cerr << shard_error << "\n";
    return kExitBadInput;
  }
  const std::string shard = engine::ShardName(shard_index, shard_count);
  engine::ExperimentSpec spec;
  try {
    spec = LoadRunSpec(args, registry);
  } catch (const engine::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  const int trials = static_cast<int>(engine::ShardTrials(spec, shard_index, shard_count).size());
  if (trials == 0) {
    std::cerr << "--shard " << args.shard << ": the spec has only "
              << engine::ExpandTrials(spec).size() << " trial(s), so this shard has none\n";
    return kExitBadInput;
  }
  const bool quiet = args.quiet || !writes;
  const engine::RunOptions options =
      MakeRunOptions(args, spec, registry, team, shard_index, shard_count, trials, quiet);
  const int verdict = writes ? CheckRunOutput(args, spec, shard, options.out_path) : kGoOn;
  if (team != nullptr) {
    const int agreed = AgreeOnVerdict(*team, verdict);
    if (agreed != kGoOn) return agreed;
  } else if (verdict != kGoOn) {
    return verdict;
  }
  std::signal(SIGINT, HandleInterrupt);
  std::signal(SIGTERM, HandleInterrupt);
  if (!quiet) {
    std::cerr << "im3hrl run " << spec.path << ": " << trials << " trial(s) on " << options.threads
              << " thread(s)"
              << (options.trial_threads > 1
                      ? " x " + std::to_string(options.trial_threads) + " per trial"
                      : std::string())
              << (team != nullptr
                      ? ", each on " + std::to_string(team->size()) + " MPI ranks" +
                            (team->machines() > 1
                                 ? " on " + std::to_string(team->machines()) + " machines"
                                 : std::string())
                      : std::string())
              << " -> " << options.out_path << "\n";
  }
  engine::RunSummary summary;
  try {
    summary = engine::RunExperiment(spec, registry, options);
  } catch (const engine::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  }
  return ReportRun(summary, writes, quiet, team);
}

int MergeCommand(const MergeArgs& args) {
  const engine::Registry registry = BuildRegistry();
  bool exists = false;
  const std::string refusal = CheckOutput(args.out, args.force, exists);
  if (!refusal.empty()) {
    std::cerr << refusal << "\n";
    return kExitBadInput;
  }
  for (const std::string& input : args.inputs) {
    if (input == args.out) {
      std::cerr << args.out << " is both an input and --out; write the merge elsewhere\n";
      return kExitBadInput;
    }
  }
  engine::MergeOptions options;
  options.any_build = args.any_build;
  options.methods = args.methods;
  options.seeds = args.seeds;
  options.command_line = args.command_line;
  try {
    const engine::MergeSummary summary =
        engine::MergeResults(args.inputs, args.out, options, registry);
    std::cerr << "merged " << args.inputs.size()
              << (args.inputs.size() == 1 ? " file: " : " files: ") << summary.methods
              << " method(s) x " << summary.seeds.size() << " seed(s) = " << summary.trials
              << " trials" << (summary.mixed_builds ? " (from different builds)" : "") << " -> "
              << args.out << "\n";
  } catch (const engine::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

int ValidateCommand(const RunArgs& args, bool print_spec) {
  const engine::Registry registry = BuildRegistry();
  engine::ExperimentSpec spec;
  try {
    spec = LoadRunSpec(args, registry);
  } catch (const engine::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<engine::Trial> trials = engine::ExpandTrials(spec);
  std::cout << spec.path << ": ok, " << spec.methods.size() << " method(s) x "
            << spec.experiment.seeds.size() << " seed(s) = " << trials.size() << " trial(s)\n";
  for (const engine::Trial& trial : trials) {
    const engine::MethodSpec& m = spec.methods[trial.method];
    const engine::ScheduleConfig& s = m.schedule;
    std::cout << "  " << m.name << "/seed_" << trial.seed << "  algorithm=" << m.algorithm
              << " env=" << m.env_type << "  " << s.epochs << " epochs x " << s.cycles
              << " cycles x " << s.episodes_per_cycle()
              << " episodes = " << engine::TotalTrainingEpisodes(s) << " training episodes, "
              << s.updates << " updates/cycle\n";
  }
  if (print_spec) std::cout << "\n" << spec.EffectiveToml();
  return kExitOk;
}

int InspectCommand(const std::string& path) {
  engine::RunResults run;
  if (!ReadOrReport(path, run)) return kExitBadInput;
  std::cout << run.path << ": status " << engine::StatusName(run.status);
  if (run.opened_while_incomplete)
    std::cout << " (file still open for writing, or its writer died)";
  std::cout << "\n  format " << run.format << " v" << run.format_version << ", spec "
            << run.spec_path << "\n  started " << run.started << ", finished "
            << (run.finished.empty() ? "-" : run.finished) << "\n  " << run.build << "\n";
  if (!run.error.empty()) std::cout << "  error: " << run.error << "\n";
  std::string last_method;
  for (const engine::TrialResults& t : run.trials) {
    if (t.method != last_method) {
      std::cout << "\n"
                << t.method << " (" << t.algorithm << ")\n  trial      status    wall_s"
                << "  evals   episode";
      for (const std::string& m : t.modules) std::cout << "  " << m;
      std::cout << "  achievable\n";
      last_method = t.method;
    }
    const size_t n = t.eval_episode.size();
    char head[128];
    std::snprintf(head, sizeof(head), "  seed_%-5lld %-9s %7.1f %6zu %9lld",
                  static_cast<long long>(t.seed), engine::StatusName(t.status), t.wall_seconds, n,
                  static_cast<long long>(n ? t.eval_episode.back() : 0));
    std::cout << head;
    for (size_t m = 0; m < t.modules.size(); ++m) {
      const float v = n ? t.eval_success[(n - 1) * t.modules.size() + m] : NAN;
      std::cout << "  " << std::string(t.modules[m].size() > 5 ? t.modules[m].size() - 5 : 0, ' ')
                << FormatRate(v);
    }
    std::cout << "  " << FormatRate(n ? t.eval_success_achievable.back() : NAN) << "\n";
    if (!t.error.empty()) std::cout << "    error: " << t.error << "\n";
  }
  return kExitOk;
}

int EvaluateCommand(const std::string& path) {
  engine::RunResults run;
  if (!ReadOrReport(path, run)) return kExitBadInput;
  char line[256];
  for (const engine::TrialResults& t : run.trials) {
    for (const engine::ModuleEvaluation& e : engine::FinalEvaluation(t)) {
      std::snprintf(line, sizeof(line), "EVAL %s success=%.4f episodes=%d trial=%s/seed_%lld",
                    e.module.c_str(), e.success, e.episodes, t.method.c_str(),
                    static_cast<long long>(t.seed));
      std::cout << line << "\n";
    }
  }
  for (const engine::MethodEvaluation& method : engine::FinalEvaluationAcrossSeeds(run)) {
    for (const engine::ModuleEvaluation& e : method.modules) {
      std::snprintf(line, sizeof(line), "EVAL %s success=%.4f episodes=%d method=%s seeds=%d",
                    e.module.c_str(), e.success, e.episodes, method.method.c_str(), e.seeds);
      std::cout << line << "\n";
    }
  }
  return kExitOk;
}

int VersionCommand() {
  std::cout << engine::BuildFingerprint() << "\n";
  // Not part of the fingerprint: neither changes a result's bits (docs/scale.md).
  std::cout << "parallel: OpenMP " << (engine::HaveParallelThreads() ? "yes" : "no")
            << ", MPI: " << engine::MpiLibrary() << "\n";
  return kExitOk;
}

}  // namespace im3hrl::experiments

namespace im3hrl::experiments {
namespace {

void AddSpecOptions(CLI::App* command, RunArgs& args) {
  command->add_option("spec", args.spec, "experiment spec (TOML)")->required();
  command->add_option("--set", args.set, "override a spec key: --set schedule.epochs=5")
      ->take_all();
  command->add_option("--method", args.methods, "run only this method (repeatable)");
  command->add_option("--seed", args.seeds, "run these seeds instead of the spec's")
      ->check(SeedIn(std::numeric_limits<int64_t>::max()));
}

void AddRunCommand(CLI::App& app, const std::string& command_line, CommandList& commands) {
  auto args = std::make_shared<RunArgs>();
  args->command_line = command_line;
  CLI::App* run = app.add_subcommand("run", "run an experiment spec and write its result file");
  AddSpecOptions(run, *args);
  run->add_option("--out", args->out, "result file (default results/<name>.h5)");
  run->add_option("--threads", args->threads,
                  "trials run in parallel (default: cores / --trial-threads)")
      ->check(CLI::Range(1, 1024));
  run->add_option("--trial-threads", args->trial_threads,
                  "cores each trial uses (its episodes, DDPG updates and model rollouts; "
                  "default 1; same results)")
      ->check(CLI::Range(1, 256));
  run->add_flag("--quiet", args->quiet, "no progress output");
  run->add_flag("--force", args->force, "replace an existing complete result file");
  run->add_flag("--reuse", args->reuse,
                "do nothing if the result file is complete and was written by this build "
                "(clean checkout) from the same effective spec");
  run->add_flag("--reuse-any-build", args->reuse_any_build,
                "do nothing if the result file is complete and was written from the same "
                "effective spec, by whichever build (a study carried over several commits)");
  run->add_option("--shard", args->shard,
                  "i/n: run only every n-th trial from the i-th (0-based), for a cluster array; "
                  "join the shards with `merge`");
  auto mpi_name = std::make_shared<std::string>();
  run->add_option("--mpi", *mpi_name,
                  "under mpirun: 'trials' shares the trials out over the ranks (shards merged by "
                  "rank 0), 'data' runs each trial on all ranks, their workers shared out "
                  "(same results as one process)")
      ->check(CLI::IsMember({"trials", "data"}));
  run->add_flag("--no-shared-memory", args->no_shared_memory,
                "with --mpi data: every rank gathers every gradient chunk as messages, rather "
                "than the ranks of a machine sharing them in memory (same results)");
  run->add_option("--ranks-per-machine", args->ranks_per_machine,
                  "with --mpi data: every R consecutive ranks count as one machine, whose ranks "
                  "share memory and pass other machines only sums (default: the machines MPI "
                  "reports; same results either way)")
      ->check(CLI::Range(1, 1000000));
  run->add_option("--checkpoint-every", args->checkpoint_every,
                  "save each trial's state every K epochs under OUT.ckpt/ (0: never; default: "
                  "every 10 for specs of >= 100 epochs whose algorithms can all be checkpointed)")
      ->check(CLI::Range(0, 1000000));
  run->add_flag("--resume", args->resume,
                "continue the trials of an interrupted run from their checkpoints in OUT.ckpt/ "
                "(bit-identical to an uninterrupted run)");
  commands.emplace_back(run, [args, mpi_name] {
    args->mpi = *mpi_name == "data"     ? MpiMode::kData
                : *mpi_name == "trials" ? MpiMode::kTrials
                                        : MpiMode::kNone;
    return RunCommand(*args);
  });
}

void AddMergeCommand(CLI::App& app, const std::string& command_line, CommandList& commands) {
  auto args = std::make_shared<MergeArgs>();
  args->command_line = command_line;
  CLI::App* merge = app.add_subcommand(
      "merge",
      "join complete result files of one spec (shards, or runs of other seeds or methods), or "
      "keep some of their trials");
  merge
      ->add_option("files", args->inputs,
                   "result files to join (at least two, or one with --method / --seed)")
      ->required();
  merge->add_option("--out", args->out, "the merged result file")->required();
  merge->add_flag("--force", args->force, "replace an existing result file at --out");
  merge->add_flag("--any-build", args->any_build,
                  "accept inputs written by different builds (recorded per trial)");
  merge->add_option("--method", args->methods,
                    "keep only this method's trials (repeatable; e.g. to split a file by method)");
  merge->add_option("--seed", args->seeds, "keep only this seed's trials (repeatable)");
  commands.emplace_back(merge, [args] { return MergeCommand(*args); });
}

void AddValidateCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<RunArgs>();
  auto print_spec = std::make_shared<bool>(false);
  CLI::App* validate =
      app.add_subcommand("validate", "parse and validate a spec, print its trials");
  AddSpecOptions(validate, *args);
  validate->add_flag("--print-spec", *print_spec, "also print the full spec after overrides");
  commands.emplace_back(validate,
                        [args, print_spec] { return ValidateCommand(*args, *print_spec); });
}

}  // namespace

void AddRunCommands(CLI::App& app, const std::string& command_line, CommandList& commands) {
  AddRunCommand(app, command_line, commands);
  AddMergeCommand(app, command_line, commands);
  AddValidateCommand(app, commands);
}

void AddFileCommands(CLI::App& app, CommandList& commands) {
  auto inspect_path = std::make_shared<std::string>();
  CLI::App* inspect = app.add_subcommand("inspect", "summarise a result file");
  inspect->add_option("file", *inspect_path, "result file (.h5 or .h5.part)")->required();
  commands.emplace_back(inspect, [inspect_path] { return InspectCommand(*inspect_path); });
  auto evaluate_path = std::make_shared<std::string>();
  CLI::App* evaluate =
      app.add_subcommand("evaluate", "print EVAL lines for the last evaluation of each trial");
  evaluate->add_option("file", *evaluate_path, "result file (.h5 or .h5.part)")->required();
  commands.emplace_back(evaluate, [evaluate_path] { return EvaluateCommand(*evaluate_path); });
  CLI::App* version = app.add_subcommand("version", "print the build fingerprint");
  commands.emplace_back(version, [] { return VersionCommand(); });
  CLI::App* schema = app.add_subcommand(
      "schema", "print the series of a result file's trials as JSON (analysis/result_schema.json)");
  commands.emplace_back(schema, [] {
    std::cout << engine::ResultSchemaJson();
    return kExitOk;
  });
}

}  // namespace im3hrl::experiments
