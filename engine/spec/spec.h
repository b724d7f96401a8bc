// engine/spec/spec.h — experiment specs: TOML in, a validated ExperimentSpec out.
// A spec names the experiment and its seeds, a [schedule], an [env] (with optional
// [[perturbation]] entries) and one or more [[method]] tables; a method may override any
// schedule or env key for itself (`schedule.updates = 50` inside its table). Command-line
// overrides (`--set schedule.epochs=5`, `--set method.CURIOUS.epsilon=0.3`) are applied first.
// Every problem is reported with file:line:col and the key; nothing runs until all are fixed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/schedule.h"
#include "engine/spec/registry.h"

namespace im3hrl::engine {

struct ExperimentConfig {
  std::string name;
  std::string description;
  std::vector<int64_t> seeds;

  template <typename V>
  void Visit(V& v) {
    v("name", name, kRequired);
    v("description", description);
    v("seeds", seeds, kRequired);
  }
  void Validate() const;
};

struct MethodSpec {
  std::string name;
  std::string algorithm;
  std::string env_type;
  ScheduleConfig schedule;
  std::shared_ptr<const ParamsBase> env;
  std::shared_ptr<const ParamsBase> params;
  SourceLocation location;  // the [[method]] table
};

struct ExperimentSpec {
  ExperimentConfig experiment;
  std::vector<MethodSpec> methods;
  std::string path;                    // the spec file
  std::string source_text;             // the file as written
  std::vector<std::string> overrides;  // --set arguments, in order

  // The full spec after overrides, every default explicit; re-parsing it gives this spec.
  std::string EffectiveToml() const;
};

struct Trial {
  int method = 0;  // index into ExperimentSpec::methods
  int64_t seed = 0;
};

// Methods × seeds, method-major, in spec order.
std::vector<Trial> ExpandTrials(const ExperimentSpec& spec);

struct SpecOptions {
  std::vector<std::string> set;      // KEY=VALUE overrides
  std::vector<std::string> methods;  // run only these methods (empty: all)
  std::vector<int64_t> seeds;        // replace the spec's seed list (empty: keep)
};

// Parses and validates; throws SpecError (all problems, each with its location) or InputError.
ExperimentSpec ParseSpec(const std::string& text, const std::string& path,
                         const SpecOptions& options, const Registry& registry);
// Reads at most 1 MiB; a missing file, a directory or an unreadable one throws InputError
// with the OS's reason.
ExperimentSpec LoadSpec(const std::string& path, const SpecOptions& options,
                        const Registry& registry);

// Builds every method's env and agent once, as a trial would, and drops them: limits that
// join several sections (replay capacity × workers, an algorithm's env) and allocations too
// large for this machine then fail as bad input before any file is written, not in a trial.
// Throws SpecError naming each failing method.
void PreflightSpec(const ExperimentSpec& spec, const Registry& registry);

}  // namespace im3hrl::engine
