// tests/experiments/spec_test_helpers.h — reading a spec text with the program's registry (every
// algorithm and env, nested learners included), for the spec tests.
#pragma once

#include <string>

#include "engine/core/check.h"
#include "engine/spec/spec.h"
#include "experiments/cli/registry.h"

namespace im3hrl {

inline const engine::Registry& ProgramRegistry() {
  static const engine::Registry registry = experiments::BuildRegistry();
  return registry;
}

// The InputError's message of reading `text`, or "" if it reads.
inline std::string SpecError(const std::string& text, const std::string& path,
                             const engine::SpecOptions& options = {}) {
  try {
    engine::ParseSpec(text, path, options, ProgramRegistry());
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace im3hrl
