// experiments/cli/main.cc — the im3hrl command-line program.
#include <hdf5.h>
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "engine/spec/spec_reader.h"
#include "experiments/bench/bench_fgrs.h"
#include "experiments/bench/bench_memory.h"
#include "experiments/bench/bench_nn.h"
#include "experiments/bench/bench_scale.h"
#include "experiments/cli/arm_commands.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/expert_commands.h"

namespace {

// A seed: a decimal integer in [0, max]. CLI11 alone clamps an int64 beyond 2^63 - 1 silently
// and words a negative one as a 309-digit double range.
CLI::Validator SeedIn(long long max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        const std::string range = "a seed is an integer in [0, " + std::to_string(max) + "]";
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
          return "\"" + text + "\" is not a seed: " + range;
        }
        errno = 0;
        const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE || value > static_cast<unsigned long long>(max)) {
          return text + " is too large: " + range;
        }
        return "";
      },
      "SEED");
}

// CLI11 answers an unknown subcommand with "A subcommand is required"; name it instead.
bool UnknownSubcommand(CLI::App& app, int argc, char** argv, int position) {
  if (argc <= position || argv[position][0] == '-') return false;
  const std::string word = argv[position];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names.push_back(sub->get_name());
  }
  if (std::find(names.begin(), names.end(), word) != names.end()) return false;
  std::string message = "im3hrl: unknown subcommand \"" + word + "\"";
  const std::string suggestion = im3hrl::engine::DidYouMean(word, names);
  if (!suggestion.empty()) message += " (did you mean " + suggestion + "?)";
  message += "; known:";
  for (const std::string& name : names) message += " " + name;
  std::cerr << message << "\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  // HDF5's atexit handler closes files left open; after a failed close (a full disk) it
  // dereferences freed state and segfaults. We close every handle ourselves.
  H5dont_atexit();

  // Eigen allocates GEMM packing buffers per product; glibc's default thresholds serve them with
  // fresh mmaps every time (3.4x slower networks, engineering notes §7.1). Raise them once.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);

  using namespace im3hrl::experiments;
  CLI::App app{"im3hrl: seeded batch experiments for modular goal-conditioned RL"};
  app.require_subcommand(1);

  RunArgs run_args;
  for (int i = 0; i < argc; ++i) run_args.command_line += (i ? " " : "") + std::string(argv[i]);
  auto add_spec_options = [&](CLI::App* command) {
    command->add_option("spec", run_args.spec, "experiment spec (TOML)")->required();
    command->add_option("--set", run_args.set, "override a spec key: --set schedule.epochs=5")
        ->take_all();
    command->add_option("--method", run_args.methods, "run only this method (repeatable)");
    command->add_option("--seed", run_args.seeds, "run these seeds instead of the spec's")
        ->check(SeedIn(std::numeric_limits<int64_t>::max()));
  };

  CLI::App* run = app.add_subcommand("run", "run an experiment spec and write its result file");
  add_spec_options(run);
  run->add_option("--out", run_args.out, "result file (default results/<name>.h5)");
  run->add_option("--threads", run_args.threads,
                  "trials run in parallel (default: cores / --trial-threads)")
      ->check(CLI::Range(1, 1024));
  run->add_option("--trial-threads", run_args.trial_threads,
                  "cores each trial uses (its episodes, DDPG updates and model rollouts; "
                  "default 1; same results)")
      ->check(CLI::Range(1, 256));
  run->add_flag("--quiet", run_args.quiet, "no progress output");
  run->add_flag("--force", run_args.force, "replace an existing complete result file");
  run->add_flag("--reuse", run_args.reuse,
                "do nothing if the result file is complete and was written by this build "
                "(clean checkout) from the same effective spec");
  run->add_flag("--reuse-any-build", run_args.reuse_any_build,
                "do nothing if the result file is complete and was written from the same "
                "effective spec, by whichever build (a study carried over several commits)");
  run->add_option("--shard", run_args.shard,
                  "i/n: run only every n-th trial from the i-th (0-based), for a cluster array; "
                  "join the shards with `merge`");

  run->add_option("--mpi", run_args.mpi,
                  "under mpirun: 'trials' shares the trials out over the ranks (shards merged by "
                  "rank 0), 'data' runs each trial on all ranks, their workers shared out "
                  "(same results as one process)")
      ->check(CLI::IsMember({"trials", "data"}));
  run->add_flag("--no-shared-memory", run_args.no_shared_memory,
                "with --mpi data: ranks on one machine exchange their gradient chunks as "
                "messages, as across machines, rather than through shared memory (same results)");
  run->add_option("--checkpoint-every", run_args.checkpoint_every,
                  "save each trial's state every K epochs under OUT.ckpt/ (0: never; default: "
                  "every 10 for specs of >= 100 epochs whose algorithms can all be checkpointed)")
      ->check(CLI::Range(0, 1000000));
  run->add_flag("--resume", run_args.resume,
                "continue the trials of an interrupted run from their checkpoints in OUT.ckpt/ "
                "(bit-identical to an uninterrupted run)");

  MergeArgs merge_args;
  merge_args.command_line = run_args.command_line;
  CLI::App* merge = app.add_subcommand(
      "merge",
      "join complete result files of one spec (shards, or runs of other seeds or methods), or "
      "keep some of their trials");
  merge
      ->add_option("files", merge_args.inputs,
                   "result files to join (at least two, or one with --method / --seed)")
      ->required();
  merge->add_option("--out", merge_args.out, "the merged result file")->required();
  merge->add_flag("--force", merge_args.force, "replace an existing result file at --out");
  merge->add_flag("--any-build", merge_args.any_build,
                  "accept inputs written by different builds (recorded per trial)");
  merge->add_option("--method", merge_args.methods,
                    "keep only this method's trials (repeatable; e.g. to split a file by method)");
  merge->add_option("--seed", merge_args.seeds, "keep only this seed's trials (repeatable)");

  bool print_spec = false;
  CLI::App* validate =
      app.add_subcommand("validate", "parse and validate a spec, print its trials");
  add_spec_options(validate);
  validate->add_flag("--print-spec", print_spec, "also print the full spec after overrides");

  std::string inspect_path;
  CLI::App* inspect = app.add_subcommand("inspect", "summarise a result file");
  inspect->add_option("file", inspect_path, "result file (.h5 or .h5.part)")->required();

  std::string evaluate_path;
  CLI::App* evaluate =
      app.add_subcommand("evaluate", "print EVAL lines for the last evaluation of each trial");
  evaluate->add_option("file", evaluate_path, "result file (.h5 or .h5.part)")->required();

  app.add_subcommand("version", "print the build fingerprint");

  BenchMemoryArgs bench_memory_args;
  BenchNnArgs bench_nn_args;
  CLI::App* bench = app.add_subcommand("bench", "benchmarks (docs/benchmarks.md)");
  bench->require_subcommand(1);
  CLI::App* bench_nn = bench->add_subcommand("nn", "network speed vs libtorch on one core");
  bench_nn->add_option("--repetitions", bench_nn_args.repetitions, "timed repetitions (median)")
      ->check(CLI::Range(1, 1000));
  bench_nn->add_option("--torch-bench", bench_nn_args.torch_bench,
                       "path of the libtorch program (default: this build's tests/bench)");
  BenchScaleArgs bench_scale_args;
  CLI::App* bench_scale =
      bench->add_subcommand("scale", "one trial and one paper-size update on 1 and 2 cores");
  bench_scale->add_option("--repetitions", bench_scale_args.repetitions, "timed updates")
      ->check(CLI::Range(1, 100));
  bench_scale->add_option("--cycles", bench_scale_args.cycles, "cycles of the timed trial")
      ->check(CLI::Range(1, 1000));
  bench_scale
      ->add_option("--rounds", bench_scale_args.rounds,
                   "alternating rounds of 1 and 2 threads (medians reported)")
      ->check(CLI::Range(1, 20));
  BenchScaleArgs bench_mpi_args;
  CLI::App* bench_mpi = bench->add_subcommand(
      "mpi", "under mpirun: one trial and one paper-size update on 1 rank and on all ranks");
  bench_mpi->add_option("--repetitions", bench_mpi_args.repetitions, "timed updates")
      ->check(CLI::Range(1, 100));
  bench_mpi->add_option("--cycles", bench_mpi_args.cycles, "cycles of the timed trial")
      ->check(CLI::Range(1, 1000));
  bench_mpi
      ->add_option("--rounds", bench_mpi_args.rounds,
                   "alternating rounds of rank 0 alone and all ranks (medians reported)")
      ->check(CLI::Range(1, 20));
  BenchFgrsArgs bench_fgrs_args;
  CLI::App* bench_fgrs =
      bench->add_subcommand("fgrs", "one FGRS relabel of a paper-size minibatch vs a DDPG update");
  bench_fgrs->add_option("--repetitions", bench_fgrs_args.repetitions, "timed repetitions")
      ->check(CLI::Range(1, 100));
  bench_fgrs->add_option("--backend", bench_fgrs_args.backend, "networks' GEMM: eigen or onednn")
      ->check(CLI::IsMember({"eigen", "onednn"}));
  bench_fgrs->add_option("--precision", bench_fgrs_args.precision, "fp32 or bf16 (onednn)")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  bench_fgrs
      ->add_option("--threads", bench_fgrs_args.threads,
                   "threads for the members and the update (as --trial-threads)")
      ->check(CLI::Range(1, 64));
  bench_fgrs->add_option("--workers", bench_fgrs_args.workers, "minibatch = workers x 256")
      ->check(CLI::Range(1, 64));
  CLI::App* bench_memory =
      bench->add_subcommand("memory", "peak memory of one trial at the paper's buffer sizes");
  bench_memory
      ->add_option("--buffer-transitions", bench_memory_args.buffer_transitions,
                   "transitions per module buffer")
      ->check(CLI::Range(50, 100000000));
  bench_memory->add_option("--updates", bench_memory_args.updates, "paper-scale updates")
      ->check(CLI::Range(1, 1000));
  bench_memory
      ->add_option("--checkpoint", bench_memory_args.checkpoint_dir,
                   "then write and read the trial's checkpoint in this folder")
      ->check(CLI::ExistingDirectory);

  TraceArgs trace_args;
  CLI::App* trace = app.add_subcommand("trace", "replay actions on the Fetch arm, print a CSV");
  trace->add_option("--actions", trace_args.actions, "CSV, 4 numbers per env step")->required();
  trace->add_option("--cubes", trace_args.cubes, "cube positions x0,y0,x1,y1")->delimiter(',');
  trace->add_option("--seed", trace_args.seed, "placements seed when --cubes is not given")
      ->check(SeedIn(std::numeric_limits<int>::max()));

  RenderArgs render_args;
  CLI::App* render = app.add_subcommand("render", "draw an episode of the Fetch arm to a PNG");
  render->add_option("--task", render_args.task, "scripted episode: push, pick or stack");
  render->add_option("--actions", render_args.actions, "replay this action CSV instead");
  render->add_option("--out", render_args.out, "PNG file");
  render->add_option("--seed", render_args.seed, "placements seed")
      ->check(SeedIn(std::numeric_limits<int>::max()));
  render->add_option("--frames", render_args.frames, "frames in the contact sheet");
  render->add_option("--columns", render_args.columns, "frames per row");
  render->add_option("--width", render_args.width, "frame width in pixels");
  render->add_option("--height", render_args.height, "frame height in pixels");

  BenchEnvArgs bench_args;
  CLI::App* bench_env = bench->add_subcommand("env", "Fetch env steps/s, ours vs MuJoCo 2.2.2");
  bench_env->add_option("--runs", bench_args.runs, "interleaved runs; medians are reported");
  bench_env->add_option("--steps", bench_args.steps, "env steps per run");
  bench_env->add_option("--mujoco-model", bench_args.mujoco_model, "PickAndPlace XML");
  bench_env->add_option("--reference-bin", bench_args.reference_bin, "fetch_mujoco_bench path");

  ExpertsArgs experts_args;
  CLI::App* experts =
      app.add_subcommand("experts", "success per module of the scripted experts (or random)");
  experts->add_option("--episodes", experts_args.episodes, "episodes per module");
  experts->add_option("--modules", experts_args.modules, "modules to run (default: all)")
      ->delimiter(',');
  experts->add_option("--policy", experts_args.policy, "expert or random");
  experts->add_option("--seed", experts_args.seed, "root seed of the episodes' streams")
      ->check(SeedIn(std::numeric_limits<int64_t>::max()));
  experts->add_option("--distractors", experts_args.distractors, "0 (4 modules) or 4 (8)");
  experts->add_flag("--failures", experts_args.failures, "list the failed episodes");

  if (UnknownSubcommand(app, argc, argv, 1)) return kExitBadInput;
  if (argc > 1 && std::string(argv[1]) == "bench" && UnknownSubcommand(*bench, argc, argv, 2)) {
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  if (run->parsed()) return RunCommand(run_args);
  if (validate->parsed()) return ValidateCommand(run_args, print_spec);
  if (merge->parsed()) return MergeCommand(merge_args);
  if (inspect->parsed()) return InspectCommand(inspect_path);
  if (evaluate->parsed()) return EvaluateCommand(evaluate_path);
  if (bench_nn->parsed()) return BenchNnCommand(bench_nn_args);
  if (bench_fgrs->parsed()) return BenchFgrsCommand(bench_fgrs_args);
  if (bench_scale->parsed()) return BenchScaleCommand(bench_scale_args);
  if (bench_mpi->parsed()) return BenchMpiCommand(bench_mpi_args);
  if (bench_memory->parsed()) return BenchMemoryCommand(bench_memory_args);
  if (trace->parsed()) return TraceCommand(trace_args);
  if (render->parsed()) return RenderCommand(render_args);
  if (bench_env->parsed()) return BenchEnvCommand(bench_args);
  if (experts->parsed()) return ExpertsCommand(experts_args);
  return VersionCommand();
}
