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

// OpenBLAS, where it is the machine's libblas.so.3 (Simbody's LAPACK loads it), starts a thread
// pool as it loads. Under a memory limit (ulimit -v of a few hundred MB) a pool thread retries
// a failing allocation forever, and the process never exits. The engine runs no parallel BLAS
// (Simbody's solves are small), so it runs with one BLAS thread; the setting is read only as the
// library loads, hence one re-exec, and only where OpenBLAS is loaded.
void UseOneBlasThread(char** argv) {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr) return;
  if (dlopen("libopenblas.so.0", RTLD_NOW | RTLD_NOLOAD) == nullptr) return;
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  execv("/proc/self/exe", argv);  // on failure, go on as before
}

}  // namespace

int main(int argc, char** argv) {
  UseOneBlasThread(argv);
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
