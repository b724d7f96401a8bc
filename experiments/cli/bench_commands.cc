// The `bench` group's options (the benchmarks themselves live in experiments/bench/).
#include <iostream>

#include "engine/core/check.h"
#include "engine/spec/spec.h"
#include "experiments/bench/bench_fgrs.h"
#include "experiments/bench/bench_memory.h"
#include "experiments/bench/bench_nn.h"
#include "experiments/bench/bench_scale.h"
#include "experiments/cli/command_line.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/registry.h"

namespace im3hrl::experiments {
namespace {

void AddBenchNn(CLI::App& bench, CommandList& commands) {
  auto args = std::make_shared<BenchNnArgs>();
  CLI::App* nn = bench.add_subcommand("nn", "network speed vs libtorch on one core");
  nn->add_option("--repetitions", args->repetitions, "timed repetitions (median)")
      ->check(CLI::Range(1, 1000));
  nn->add_option("--torch-bench", args->torch_bench,
                 "path of the libtorch program (default: this build's tests/bench)");
  args->paper_spec = "experiments/paper/fig10_fgrs_vs_her.toml";
  nn->add_option("--paper-spec", args->paper_spec,
                 "the spec whose schedule the paper-scale projections use (its first method's)")
      ->capture_default_str();
  commands.emplace_back(nn, [args] {
    // The projection's cycles and updates come from the spec, not from constants here.
    try {
      const engine::Registry registry = BuildRegistry();
      const engine::ExperimentSpec spec =
          engine::LoadSpec(args->paper_spec, engine::SpecOptions{}, registry);
      const engine::ScheduleConfig& schedule = spec.methods.front().schedule;
      args->paper_cycles = static_cast<int64_t>(schedule.epochs) * schedule.cycles;
      args->paper_updates = schedule.updates;
    } catch (const engine::InputError& e) {
      std::cerr << "error: --paper-spec: " << e.what() << "\n";
      return kExitBadInput;
    }
    return BenchNnCommand(*args);
  });
}

// `bench scale` (1 and 2 threads) and `bench mpi` (1 rank and all ranks): the same options.
void AddBenchScale(CLI::App& bench, CommandList& commands, bool mpi) {
  auto args = std::make_shared<BenchScaleArgs>();
  CLI::App* scale =
      mpi ? bench.add_subcommand(
                "mpi",
                "under mpirun: one trial and one paper-size update on 1 rank and on all ranks")
          : bench.add_subcommand("scale", "one trial and one paper-size update on 1 and 2 cores");
  scale->add_option("--repetitions", args->repetitions, "timed updates")->check(CLI::Range(1, 100));
  scale->add_option("--cycles", args->cycles, "cycles of the timed trial")
      ->check(CLI::Range(1, 1000));
  scale
      ->add_option("--im3hrl-cycles", args->im3hrl_cycles,
                   "cycles of the IM3HRL trial's timed epoch, FGRS active (0: leave it out)")
      ->check(CLI::Range(0, 1000));
  scale
      ->add_option("--rounds", args->rounds,
                   mpi ? "alternating rounds of rank 0 alone and all ranks (medians reported)"
                       : "alternating rounds of 1 and 2 threads (medians reported)")
      ->check(CLI::Range(1, 20));
  if (mpi) {
    scale
        ->add_option("--ranks-per-machine", args->ranks_per_machine,
                     "every R consecutive ranks count as one machine (shared memory within it, "
                     "sums passed between machines; default: the machines MPI reports)")
        ->check(CLI::Range(1, 1000000));
  }
  commands.emplace_back(
      scale, [args, mpi] { return mpi ? BenchMpiCommand(*args) : BenchScaleCommand(*args); });
}

void AddBenchFgrs(CLI::App& bench, CommandList& commands) {
  auto args = std::make_shared<BenchFgrsArgs>();
  CLI::App* fgrs = bench.add_subcommand(
      "fgrs", "FGRS and a paper-size IM3HRL update: cost, serial fraction, projection");
  fgrs->add_option("--repetitions", args->repetitions, "timed repetitions")
      ->check(CLI::Range(1, 100));
  fgrs->add_option("--backend", args->backend, "networks' GEMM: eigen or onednn")
      ->check(CLI::IsMember({"eigen", "onednn"}));
  fgrs->add_option("--precision", args->precision, "fp32 or bf16 (onednn)")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  fgrs->add_option("--threads", args->threads,
                   "threads for the members and the update (as --trial-threads)")
      ->check(CLI::Range(1, 64));
  fgrs->add_option("--workers", args->workers, "minibatch = workers x 256")
      ->check(CLI::Range(1, 64));
  commands.emplace_back(fgrs, [args] { return BenchFgrsCommand(*args); });
}

void AddBenchMemory(CLI::App& bench, CommandList& commands) {
  auto args = std::make_shared<BenchMemoryArgs>();
  CLI::App* memory =
      bench.add_subcommand("memory", "peak memory of one trial at the paper's buffer sizes");
  memory
      ->add_option("--buffer-transitions", args->buffer_transitions,
                   "transitions per module buffer")
      ->check(CLI::Range(50, 100000000));
  memory->add_option("--updates", args->updates, "paper-scale updates")->check(CLI::Range(1, 1000));
  memory
      ->add_option("--checkpoint", args->checkpoint_dir,
                   "then write and read the trial's checkpoint in this folder")
      ->check(CLI::ExistingDirectory);
  commands.emplace_back(memory, [args] { return BenchMemoryCommand(*args); });
}

}  // namespace

CLI::App& AddBenchCommands(CLI::App& app, CommandList& commands) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks (docs/benchmarks.md)");
  bench->require_subcommand(1);
  AddBenchNn(*bench, commands);
  AddBenchScale(*bench, commands, false);
  AddBenchScale(*bench, commands, true);
  AddBenchFgrs(*bench, commands);
  AddBenchMemory(*bench, commands);
  return *bench;
}

}  // namespace im3hrl::experiments
