// engine/core/visit.h — the vocabulary of config structs' Visit functions, without the spec
// library. A config lists its fields once, in `template <class V> void Visit(V& v)`, as v("key",
// field) or v("key", field, kRequired); engine/spec/spec_reader.h runs such visitors over TOML
// tables. A header that only declares configs includes this one, so that it does not pull in
// toml++.
#pragma once

#include <cstddef>
#include <string_view>

namespace im3hrl::engine {

inline constexpr bool kRequired = true;

// A field that names one of a few options is an enum in the config and a string in the spec:
// v("predict", predict, kPredictModes) with
//   static constexpr engine::Choice<PredictMode> kPredictModes[] = {{"sample", kSample}, ...};
// The reader takes the name into the enum (a name not in the table is a spec error at its key),
// the writer writes the name back; no code compares option strings.
template <typename Enum>
struct Choice {
  std::string_view name;
  Enum value;
};

// The name `choices` gives `value` ("" if none).
template <typename Enum, size_t N>
constexpr std::string_view ChoiceName(Enum value, const Choice<Enum> (&choices)[N]) {
  for (const Choice<Enum>& c : choices) {
    if (c.value == value) return c.name;
  }
  return {};
}

}  // namespace im3hrl::engine
