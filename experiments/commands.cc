#include "experiments/commands.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "algorithms/nn/gemm_config.h"
#include "engine/build_info.h"
#include "engine/check.h"
#include "engine/experiment_runner.h"
#include "engine/final_evaluation.h"
#include "engine/result_reader.h"
#include "engine/result_reuse.h"
#include "engine/spec.h"
#include "experiments/registry.h"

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

engine::ExperimentSpec Load(const RunArgs& args, const engine::Registry& registry) {
  engine::SpecOptions options;
  options.set = args.set;
  options.methods = args.methods;
  options.seeds = args.seeds;
  return engine::LoadSpec(args.spec, options, registry);
}

// Reads a result file for inspect/evaluate; an unreadable one is reported on stderr.
bool ReadOrReport(const std::string& path, engine::RunResults& run) {
  try {
    run = engine::ReadResults(path);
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

}  // namespace

int RunCommand(const RunArgs& args) {
  const engine::Registry registry = BuildRegistry();
  engine::ExperimentSpec spec;
  try {
    spec = Load(args, registry);
  } catch (const engine::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  engine::RunOptions options;
  options.out_path = args.out.empty() ? "results/" + spec.experiment.name + ".h5" : args.out;
  const int trials = static_cast<int>(engine::ExpandTrials(spec).size());
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  options.threads = args.threads > 0 ? args.threads : std::min(cores, trials);
  options.command_line = args.command_line;
  options.nn_backends = algorithms::nn::OneDnnDescription();
  options.live_progress = !args.quiet && LiveTerminal();
  options.log = args.quiet ? nullptr : &std::cerr;
  options.stop = &g_stop_requested;
  struct stat existing;
  const bool exists = stat(options.out_path.c_str(), &existing) == 0;
  if (args.reuse && exists && engine::IsCurrentResult(options.out_path, spec.EffectiveToml())) {
    if (!args.quiet) {
      std::cerr << options.out_path
                << " is up to date (complete, same build and spec); not rerun\n";
    }
    return kExitOk;
  }
  if (!args.force && exists) {
    std::cerr << options.out_path << " exists (a finished run); use --out for another file or "
              << "--force to replace it\n";
    return kExitBadInput;
  }
  MakeParentDirectories(options.out_path);
  std::signal(SIGINT, HandleInterrupt);
  std::signal(SIGTERM, HandleInterrupt);
  if (!args.quiet) {
    std::cerr << "im3hrl run " << spec.path << ": " << trials << " trial(s) on " << options.threads
              << " thread(s) -> " << options.out_path << "\n";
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
  if (!summary.complete) {
    for (size_t i = 0; i < summary.outcomes.size(); ++i) {
      if (summary.outcomes[i].status != "complete") {
        std::cerr << "trial " << i << " " << summary.outcomes[i].status << ": "
                  << summary.outcomes[i].error << "\n";
      }
    }
    std::cerr << "run failed; partial results in " << summary.path << "\n";
    return kExitFailure;
  }
  if (!args.quiet) std::cerr << "wrote " << summary.path << "\n";
  return kExitOk;
}

int ValidateCommand(const RunArgs& args, bool print_spec) {
  const engine::Registry registry = BuildRegistry();
  engine::ExperimentSpec spec;
  try {
    spec = Load(args, registry);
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
  std::cout << run.path << ": status " << run.status;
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
                  static_cast<long long>(t.seed), t.status.c_str(), t.wall_seconds, n,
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
  return kExitOk;
}

}  // namespace im3hrl::experiments
