#include "fuzz/fuzz_inputs.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/results/final_evaluation.h"
#include "engine/results/result_reader.h"
#include "engine/spec/spec.h"
#include "sim/fixtures/point_mass_env.h"
#include "sim/tools/action_csv.h"
#include "tests/engine/fake_registry.h"

namespace im3hrl::fuzz {
namespace {

const engine::Registry& FuzzRegistry() {
  static const engine::Registry registry = [] {
    engine::Registry r = engine::fake::FakeRegistry();
    r.AddEnv<sim::fixtures::PointMassConfig>(
        "point_mass", [](const sim::fixtures::PointMassConfig& config, uint64_t) {
          return std::make_unique<sim::fixtures::PointMassEnv>(config);
        });
    return r;
  }();
  return registry;
}

}  // namespace

bool SpecInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  engine::SpecOptions options;
  std::string text = input;
  const size_t split = input.find("\n%%\n");
  if (split != std::string::npos) {
    text = input.substr(0, split + 1);
    const std::string rest = input.substr(split + 4);
    for (size_t start = 0; start <= rest.size();) {
      const size_t end = std::min(rest.find('\n', start), rest.size());
      if (end > start) options.set.push_back(rest.substr(start, end - start));
      start = end + 1;
    }
  }
  try {
    const engine::ExperimentSpec spec =
        engine::ParseSpec(text, "fuzz.toml", options, FuzzRegistry());
    // What validate and run do next with a parsed spec.
    (void)engine::ExpandTrials(spec);
    (void)spec.EffectiveToml();
    return true;
  } catch (const engine::InputError&) {
    return false;
  }
}

bool ActionCsvInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)sim::tools::ParseActionsCsv(in, "fuzz.csv");
    return true;
  } catch (const engine::InputError&) {
    return false;
  }
}

bool ResultFileInput(const uint8_t* data, size_t size, bool isolated) {
  static const std::string path = "/tmp/im3hrl_result_fuzz_" + std::to_string(getpid()) + ".h5";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  bool accepted = false;
  try {
    const engine::RunResults run =
        isolated ? engine::ReadResultsIsolated(path) : engine::ReadResults(path);
    for (const engine::TrialResults& t : run.trials) (void)engine::FinalEvaluation(t);
    (void)engine::FinalEvaluationAcrossSeeds(run);
    accepted = true;
  } catch (const engine::InputError&) {
  }
  std::remove(path.c_str());
  return accepted;
}

}  // namespace im3hrl::fuzz
