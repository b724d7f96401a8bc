// experiments/cli/main.cc — the im3hrl command-line program.
#include <dlfcn.h>
#include <hdf5.h>
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <new>
#include <string>

#include "engine/spec/spec_reader.h"
#include "experiments/cli/command_line.h"
#include "experiments/cli/commands.h"

using im3hrl::experiments::kExitFailure;
using im3hrl::experiments::kExitOk;

namespace {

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

// What a command printed must have reached stdout: a closed stdout or a full disk behind it
// would otherwise lose the output with exit status 0.
int CheckStdout(int code) {
  errno = 0;
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    const int error = errno;
    std::cerr << "error: cannot write the output to stdout"
              << (error != 0 ? std::string(": ") + std::strerror(error) : std::string()) << "\n";
    return code == kExitOk ? kExitFailure : code;
  }
  return code;
}

// Two settings the threading libraries read only as they load, hence one re-exec when either
// has to be set (and only then; ~26 ms on the 2-vCPU VM):
// - OpenBLAS, where it is the machine's libblas.so.3 (Simbody's LAPACK loads it), starts a
//   thread pool; under a memory limit (ulimit -v of a few hundred MB) a pool thread retries a
//   failing allocation forever and the process never exits. The engine runs no parallel BLAS
//   (Simbody's solves are small): one BLAS thread.
// - libgomp spins at every barrier before it sleeps. Beside other processes on the node that
//   spinning takes the core the partner thread needs: a trial on 2 threads ran 0.74x one thread
//   beside one busy core, 0.90x with a passive wait, and 1.82x (vs 1.79x) on a quiet VM
//   (bench scale, docs/scale.md). Passive, unless the user chose a policy, for the commands
//   that run trials.
void SetThreadingDefaults(int argc, char** argv) {
  bool changed = false;
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr &&
      dlopen("libopenblas.so.0", RTLD_NOW | RTLD_NOLOAD) != nullptr) {
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    changed = true;
  }
  const std::string command = argc > 1 ? argv[1] : "";
  const bool runs_trials =
      command == "run" || command == "bench" || command == "evaluate" || command == "experts";
  if (runs_trials && std::getenv("OMP_WAIT_POLICY") == nullptr &&
      std::getenv("GOMP_SPINCOUNT") == nullptr) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    changed = true;
  }
  if (changed) execv("/proc/self/exe", argv);  // on failure, go on as before
}

}  // namespace

int main(int argc, char** argv) {
  SetThreadingDefaults(argc, argv);
  // HDF5's atexit handler closes files left open; after a failed close (a full disk) it
  // dereferences freed state and segfaults. We close every handle ourselves.
  H5dont_atexit();

  // Eigen allocates GEMM packing buffers per product; glibc's default thresholds serve them with
  // fresh mmaps every time (3.4x slower networks, measured). Raise them once.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);

  using namespace im3hrl::experiments;
  CLI::App app{"im3hrl: seeded batch experiments for modular goal-conditioned RL"};
  app.require_subcommand(1);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  CommandList commands;
  AddRunCommands(app, command_line, commands);  // run, merge, validate
  AddFileCommands(app, commands);               // inspect, evaluate, version
  CLI::App& bench = AddBenchCommands(app, commands);
  AddArmCommands(app, bench, commands);  // trace, render, bench env
  AddExpertsCommand(app, commands);

  if (UnknownSubcommand(app, argc, argv, 1)) return kExitBadInput;
  if (argc > 1 && std::string(argv[1]) == "bench" && UnknownSubcommand(bench, argc, argv, 2)) {
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return CheckStdout(code == 0 ? kExitOk : kExitBadInput);
  }
  for (const auto& [command, run] : commands) {
    if (!command->parsed()) continue;
    try {
      return CheckStdout(run());
    } catch (const std::bad_alloc&) {
      std::cerr << "error: out of memory\n";
      return kExitFailure;
    }
  }
  return kExitBadInput;  // unreachable: CLI11 requires one subcommand
}
