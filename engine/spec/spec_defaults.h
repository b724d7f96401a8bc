// engine/spec/spec_defaults.h — a spec's [defaults] table: keys every method gets unless it sets
// them itself, in the spirit of MuJoCo's <default> classes. A dotted default applies to every key
// path of a method's config that equals it or ends with it at a dot; a one-part default only to
// the method's own key of that name (so that "batch_size" cannot reach model.batch_size). So
//   [defaults]
//   nn.backend = "onednn"       # ddpg.nn.*, high_level.ddpg.nn.*, model.ensemble.nn.* alike
//   window = 50
// reaches the nested learners too; where several defaults fit one key, the longest wins
// ("high_level.ddpg.nn.backend" over "nn.backend"). The effective spec written into result files
// is fully expanded, so a spec written with defaults and one without describe the same run.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

#include "engine/spec/spec_reader.h"

namespace im3hrl::engine {

class SpecDefaults {
 public:
  // Flattens `table` (may be null: no defaults) into dotted key paths; a key a method owns
  // (name, algorithm, schedule, env) is an error in `diagnostics`.
  SpecDefaults(const toml::table* table, SpecDiagnostics& diagnostics);

  bool empty() const { return entries_.empty(); }
  // The default for the key path `path` within a method ("high_level.ddpg.nn.backend"), or
  // null; records that some method has a key it fits (the typo check).
  const toml::node* Find(std::string_view path) const;
  // A default that fits no key of any method is a typo: one error each.
  void ReportUnused(SpecDiagnostics& diagnostics) const;

 private:
  struct Entry {
    std::string path;
    const toml::node* node;
    mutable bool used = false;
  };
  std::vector<Entry> entries_;
};

}  // namespace im3hrl::engine
