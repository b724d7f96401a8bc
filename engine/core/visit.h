// engine/core/visit.h — the vocabulary of config structs' Visit functions, without the spec
// library. A config lists its fields once, in `template <class V> void Visit(V& v)`, as v("key",
// field) or v("key", field, kRequired); engine/spec/spec_reader.h runs such visitors over TOML
// tables. A header that only declares configs includes this one, so that it does not pull in
// toml++.
#pragma once

namespace im3hrl::engine {

inline constexpr bool kRequired = true;

}  // namespace im3hrl::engine
