// fuzz/spec_fuzzer.cc — the spec parser on arbitrary text plus --set overrides.
// Input: TOML text, optionally followed by a line "%%" and one --set argument per line. Every
// input must end in a parsed spec or an InputError; anything else (a crash, another exception,
// undefined behaviour) is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/check.h"
#include "engine/spec.h"
#include "sim/fixtures/point_mass_env.h"
#include "tests/engine/fake_registry.h"

namespace {

const im3hrl::engine::Registry& FuzzRegistry() {
  static const im3hrl::engine::Registry registry = [] {
    im3hrl::engine::Registry r = im3hrl::engine::fake::FakeRegistry();
    r.AddEnv<im3hrl::sim::fixtures::PointMassConfig>(
        "point_mass", [](const im3hrl::sim::fixtures::PointMassConfig& config, uint64_t) {
          return std::make_unique<im3hrl::sim::fixtures::PointMassEnv>(config);
        });
    return r;
  }();
  return registry;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  im3hrl::engine::SpecOptions options;
  std::string text = input;
  const size_t split = input.find("\n%%\n");
  if (split != std::string::npos) {
    text = input.substr(0, split + 1);
    std::string rest = input.substr(split + 4);
    for (size_t start = 0; start <= rest.size();) {
      const size_t end = std::min(rest.find('\n', start), rest.size());
      if (end > start) options.set.push_back(rest.substr(start, end - start));
      start = end + 1;
    }
  }
  try {
    const im3hrl::engine::ExperimentSpec spec =
        im3hrl::engine::ParseSpec(text, "fuzz.toml", options, FuzzRegistry());
    // What validate and run do next with a parsed spec.
    (void)im3hrl::engine::ExpandTrials(spec);
    (void)spec.EffectiveToml();
  } catch (const im3hrl::engine::InputError&) {
  }
  return 0;
}
