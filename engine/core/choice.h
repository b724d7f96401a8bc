// engine/core/choice.h — a spec string that names one of a few options, resolved to an enum once.
// Configs keep such values as strings (the spec format and the recorded effective spec stay as
// written). Validate() resolves them, so that a misspelt name is a ConfigError when the spec is
// read, and the component that acts on one resolves it again at construction and keeps the enum:
// no per-step, per-episode or per-update path compares strings.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "engine/core/check.h"
#include "engine/core/visit.h"

namespace im3hrl::engine {

// The value that `choices` names `name`; otherwise throws
// ConfigError(key, "\"name\"", "must be \"a\", \"b\" or \"c\"").
template <typename Enum, size_t N>
Enum ResolveChoice(std::string_view key, std::string_view name, const Choice<Enum> (&choices)[N]) {
  for (const Choice<Enum>& choice : choices) {
    if (choice.name == name) return choice.value;
  }
  std::string names;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) names += i + 1 == N ? " or " : ", ";
    names += FormatValue(choices[i].name);
  }
  throw ConfigError(std::string(key), FormatValue(name), "must be " + names);
}

}  // namespace im3hrl::engine
