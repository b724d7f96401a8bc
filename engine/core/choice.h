// engine/core/choice.h — a name that is one of a few options, resolved to its enum through a
// Choice table (engine/core/visit.h), for the strings that are not spec fields read by the
// SpecReader (those are enums in their configs already): a ConfigError names the key, the value
// and the options.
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
