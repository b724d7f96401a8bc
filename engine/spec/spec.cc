#include "engine/spec/spec.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "engine/spec/spec_defaults.h"
#include "engine/spec/spec_file.h"

namespace im3hrl::engine {
namespace {

const std::vector<std::string> kTopLevelKeys = {"experiment",   "schedule", "env",
                                                "perturbation", "defaults", "method"};
const std::vector<std::string> kMethodOwnKeys = {"name", "algorithm", "schedule", "env"};

SourceLocation Where(const toml::node& node) { return LocationOf(node.source()); }

// Splits "a.b.c" into components.
std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

// Parses the value of a --set as TOML; a bare word becomes a string (`--set experiment.name=x`).
// Returns false (with `error`) when it is neither.
bool ParseOverrideValue(const std::string& arg, const std::string& value, toml::table& out,
                        std::string& error) {
  const std::string source = "--set " + arg;
  error = CheckKeyDepth(value, source);
  if (!error.empty()) return false;
  try {
    out = toml::parse(std::string_view("v = " + value), std::string_view(source));
    return true;
  } catch (const toml::parse_error&) {
  }
  std::string escaped;
  for (char c : value) {
    if (c == '"' || c == '\\') escaped += '\\';
    escaped += c;
  }
  try {
    out = toml::parse(std::string_view("v = \"" + escaped + "\""), std::string_view(source));
    return true;
  } catch (const toml::parse_error& e) {
    error = source + ": error: the value is neither TOML nor a plain string: " +
            std::string(e.description());
    return false;
  }
}

// An empty table whose source is the --set argument, so that errors about keys below it
// (unknown keys) name that argument instead of an unknown place.
toml::table OverrideTable(const std::string& arg) {
  toml::table parsed = toml::parse(std::string_view("v = {}"), std::string_view("--set " + arg));
  return std::move(*parsed.get("v")->as_table());
}

// The key of `--set KEY=VALUE` split at its dots, or an error (empty parts, too short or deep).
bool OverrideKey(const std::string& arg, size_t eq, const SourceLocation& where,
                 SpecDiagnostics& diagnostics, std::vector<std::string>& path) {
  path = SplitKey(arg.substr(0, eq));
  for (const std::string& part : path) {
    if (part.empty()) {
      diagnostics.Error(where, "empty component in key " + arg.substr(0, eq));
      return false;
    }
  }
  if (path.size() < 2) {
    diagnostics.Error(where,
                      "key " + path[0] + " must name a table and a key, e.g. schedule.epochs");
    return false;
  }
  if (path.size() > static_cast<size_t>(kMaxKeyDepth)) {
    diagnostics.Error(where, "the key nests deeper than " + std::to_string(kMaxKeyDepth) +
                                 " levels; a spec needs at most 4");
    return false;
  }
  return true;
}

// The table the key's first parts name: method NAME's (`next` = 2) or a top-level one, made if
// missing (`next` = 1); null after an error.
toml::table* OverrideRoot(toml::table& root, const std::vector<std::string>& path,
                          const std::string& arg, const SourceLocation& where,
                          SpecDiagnostics& diagnostics, size_t& next) {
  next = 1;
  if (path[0] != "method") {
    if (std::find(kTopLevelKeys.begin(), kTopLevelKeys.end(), path[0]) == kTopLevelKeys.end() ||
        path[0] == "perturbation") {
      std::string message = "unknown table " + path[0];
      const std::string suggestion =
          DidYouMean(path[0], {"experiment", "schedule", "env", "defaults", "method"});
      if (!suggestion.empty()) message += " (did you mean " + suggestion + "?)";
      diagnostics.Error(where, message);
      return nullptr;
    }
    if (!root.contains(path[0])) root.insert(path[0], OverrideTable(arg));
    toml::table* table = root[path[0]].as_table();
    if (table == nullptr) diagnostics.Error(where, path[0] + " is not a table in the spec");
    return table;
  }
  toml::table* table = nullptr;
  std::vector<std::string> names;
  if (toml::array* methods = root["method"].as_array(); methods != nullptr) {
    for (toml::node& m : *methods) {
      toml::table* t = m.as_table();
      if (t == nullptr) continue;
      const std::string name = (*t)["name"].value_or(std::string());
      names.push_back(name);
      if (name == path[1]) table = t;
    }
  }
  if (table == nullptr) {
    std::string message = "no method named " + path[1];
    const std::string suggestion = DidYouMean(path[1], names);
    if (!suggestion.empty()) message += " (did you mean " + suggestion + "?)";
    diagnostics.Error(where, message);
    return nullptr;
  }
  next = 2;
  if (path.size() < 3) {
    diagnostics.Error(where, "expected method.NAME.KEY");
    return nullptr;
  }
  return table;
}

void ApplyOverride(toml::table& root, const std::string& arg, SpecDiagnostics& diagnostics) {
  const SourceLocation where{"--set " + arg, 0, 0};
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    diagnostics.Error(where, "expected KEY=VALUE, e.g. --set schedule.epochs=5");
    return;
  }
  std::vector<std::string> path;
  if (!OverrideKey(arg, eq, where, diagnostics, path)) return;
  size_t next = 1;
  toml::table* table = OverrideRoot(root, path, arg, where, diagnostics, next);
  if (table == nullptr) return;
  for (; next + 1 < path.size(); ++next) {
    if (!table->contains(path[next])) table->insert(path[next], OverrideTable(arg));
    toml::table* sub = (*table)[path[next]].as_table();
    if (sub == nullptr) {
      diagnostics.Error(where, path[next] + " is not a table in the spec");
      return;
    }
    table = sub;
  }
  toml::table parsed;
  std::string error;
  if (!ParseOverrideValue(arg, arg.substr(eq + 1), parsed, error)) {
    diagnostics.Error(where, error.substr(error.find(": error: ") + 9));
    return;
  }
  // Moving (not copying) keeps the node's source, so later errors name the --set argument.
  parsed.get("v")->visit(
      [&](auto&& value) { table->insert_or_assign(path.back(), std::move(value)); });
}

const toml::table* SubTable(const toml::table& parent, std::string_view key,
                            std::string_view prefix, SpecDiagnostics& diagnostics) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    diagnostics.Error(Where(*node), std::string(prefix) + std::string(key) + " must be a table");
    return nullptr;
  }
  return node->as_table();
}

std::string RequiredString(const toml::table& table, std::string_view key,
                           const std::string& prefix, const SourceLocation& table_location,
                           SpecDiagnostics& diagnostics) {
  const toml::node* node = table.get(key);
  if (node == nullptr) {
    diagnostics.Error(table_location, "missing required key " + prefix + std::string(key));
    return {};
  }
  if (!node->is_string()) {
    diagnostics.Error(Where(*node), prefix + std::string(key) + " must be a string");
    return {};
  }
  return node->as_string()->get();
}

std::string UnknownName(const std::string& what, const std::string& name,
                        const std::vector<std::string>& known) {
  std::string message = "unknown " + what + " \"" + name + "\"";
  const std::string suggestion = DidYouMean(name, known);
  if (!suggestion.empty()) message += " (did you mean \"" + suggestion + "\"?)";
  message += "; known: ";
  for (size_t i = 0; i < known.size(); ++i) message += (i ? ", " : "") + known[i];
  return message;
}

}  // namespace

void ExperimentConfig::Validate() const {
  Require(!name.empty(), "name", name, "must not be empty");
  for (char c : name) {
    Require(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-', "name", name,
            "may hold only letters, digits, '_' and '-' (it names the result file)");
  }
  Require(!seeds.empty(), "seeds", "[]", "must list at least one seed");
  std::set<int64_t> unique;
  for (int64_t seed : seeds) {
    Require(seed >= 0, "seeds", seed, "seeds must be non-negative");
    Require(unique.insert(seed).second, "seeds", seed, "is listed twice");
  }
}

std::vector<Trial> ExpandTrials(const ExperimentSpec& spec) {
  std::vector<Trial> trials;
  for (int m = 0; m < static_cast<int>(spec.methods.size()); ++m) {
    for (int64_t seed : spec.experiment.seeds) trials.push_back({m, seed});
  }
  return trials;
}

std::string ExperimentSpec::EffectiveToml() const {
  toml::table root;
  toml::table experiment_table;
  SpecWriter(experiment_table).Write(experiment);
  root.insert("experiment", std::move(experiment_table));
  toml::array method_array;
  for (const MethodSpec& method : methods) {
    toml::table t;
    t.insert("name", method.name);
    t.insert("algorithm", method.algorithm);
    method.params->Write(t);
    toml::table schedule_table;
    SpecWriter(schedule_table).Write(method.schedule);
    t.insert("schedule", std::move(schedule_table));
    toml::table env_table;
    env_table.insert("type", method.env_type);
    method.env->Write(env_table);
    t.insert("env", std::move(env_table));
    method_array.push_back(std::move(t));
  }
  root.insert("method", std::move(method_array));
  return FormatToml(root);
}

namespace {

void CheckTopLevelKeys(const toml::table& root, SpecDiagnostics& diagnostics) {
  for (const auto& [key, node] : root) {
    if (std::find(kTopLevelKeys.begin(), kTopLevelKeys.end(), key.str()) != kTopLevelKeys.end()) {
      continue;
    }
    std::string message = "unknown table " + std::string(key.str());
    std::vector<std::string> candidates = kTopLevelKeys;
    candidates.push_back("include");  // resolved before this check: only a misspelling is left
    const std::string suggestion = DidYouMean(key.str(), candidates);
    if (!suggestion.empty()) message += " (did you mean " + suggestion + "?)";
    diagnostics.Error(LocationOf(key.source()), message);
  }
}

// [experiment], and --seed in place of its seeds (checked on their own, so that a problem names
// --seed rather than the spec's list).
void ReadExperiment(const toml::table& root, const SpecOptions& options,
                    const SourceLocation& file_location, ExperimentSpec& spec,
                    SpecDiagnostics& diagnostics) {
  const toml::table* table = SubTable(root, "experiment", "", diagnostics);
  if (table == nullptr && !root.contains("experiment")) {
    diagnostics.Error(file_location, "missing required table [experiment]");
  }
  SpecReader reader(table, "experiment.", table ? Where(*table) : file_location, diagnostics);
  spec.experiment.Visit(reader);
  reader.ReportUnknownKeys();
  if (table != nullptr && !reader.conversion_failed()) reader.ValidateConfig(spec.experiment);
  if (options.seeds.empty()) return;
  std::set<int64_t> unique;
  for (int64_t seed : options.seeds) {
    const SourceLocation where{"--seed " + std::to_string(seed), 0, 0};
    if (seed < 0) diagnostics.Error(where, "seeds must be non-negative");
    if (!unique.insert(seed).second) diagnostics.Error(where, "is given twice");
  }
  spec.experiment.seeds = options.seeds;
}

// What every [[method]] is read against: the spec's own tables and its defaults.
struct SharedTables {
  const toml::table* schedule = nullptr;
  const toml::table* env = nullptr;
  toml::table perturbations;  // the [[perturbation]] entries, presented inside the env table
  const SpecDefaults* defaults = nullptr;
};

SharedTables ReadSharedTables(toml::table& root, SpecDiagnostics& diagnostics) {
  SharedTables shared;
  shared.schedule = SubTable(root, "schedule", "", diagnostics);
  shared.env = SubTable(root, "env", "", diagnostics);
  toml::node* perturbations = root.get("perturbation");
  if (perturbations != nullptr && !perturbations->is_array_of_tables()) {
    diagnostics.Error(Where(*perturbations),
                      "perturbation must be an array of tables ([[perturbation]])");
    perturbations = nullptr;
  }
  // The [[perturbation]] entries belong to the environment.
  if (perturbations != nullptr) {
    perturbations->visit(
        [&](auto&& value) { shared.perturbations.insert("perturbation", std::move(value)); });
  }
  return shared;
}

// The method's name (unique, usable as an HDF5 group name); returns its key prefix in messages.
std::string ReadMethodName(const toml::table& m, size_t i, std::set<std::string>& names,
                           MethodSpec& method, SpecDiagnostics& diagnostics) {
  const std::string index_prefix = "method[" + std::to_string(i) + "].";
  method.name = RequiredString(m, "name", index_prefix, method.location, diagnostics);
  const std::string prefix = method.name.empty() ? index_prefix : "method." + method.name + ".";
  const bool valid_name = std::all_of(method.name.begin(), method.name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+';
  });
  if (!valid_name) {
    diagnostics.Error(Where(*m.get("name")),
                      prefix + "name = \"" + method.name +
                          "\": may hold only letters, digits, '_', '-' and '+' (it names "
                          "an HDF5 group)");
  }
  if (!method.name.empty() && !names.insert(method.name).second) {
    diagnostics.Error(Where(*m.get("name")), "duplicate method name \"" + method.name + "\"");
  }
  return prefix;
}

// The method's env: the spec's [env] under its own env.* keys, with the perturbations.
void ReadMethodEnv(const toml::table& m, const std::string& prefix, const SharedTables& shared,
                   const Registry& registry, MethodSpec& method, SpecDiagnostics& diagnostics) {
  const toml::table* m_env = SubTable(m, "env", prefix, diagnostics);
  const SourceLocation env_location = shared.env ? Where(*shared.env) : method.location;
  SpecReader env_reader({&shared.perturbations, shared.env, m_env}, "env.", env_location,
                        diagnostics);
  env_reader.Allow("type");
  const toml::node* type_node = env_reader.Find("type");
  if (type_node == nullptr) {
    std::string list;
    for (const std::string& n : registry.EnvNames()) list += (list.empty() ? "" : ", ") + n;
    diagnostics.Error(env_location, "missing required key env.type; known: " + list);
  } else if (!type_node->is_string()) {
    diagnostics.Error(Where(*type_node), "env.type must be a string");
  } else {
    method.env_type = type_node->as_string()->get();
    if (!registry.HasEnv(method.env_type)) {
      diagnostics.Error(
          Where(*type_node),
          "env.type: " + UnknownName("environment", method.env_type, registry.EnvNames()));
    } else {
      method.env = registry.ParseEnv(method.env_type, env_reader);
    }
  }
}

MethodSpec ReadMethod(const toml::table& m, size_t i, std::set<std::string>& names,
                      const SharedTables& shared, const Registry& registry,
                      SpecDiagnostics& diagnostics) {
  MethodSpec method;
  method.location = Where(m);
  const std::string prefix = ReadMethodName(m, i, names, method, diagnostics);
  method.algorithm = RequiredString(m, "algorithm", prefix, method.location, diagnostics);

  const toml::table* m_schedule = SubTable(m, "schedule", prefix, diagnostics);
  SpecReader schedule_reader({shared.schedule, m_schedule}, "schedule.",
                             shared.schedule ? Where(*shared.schedule) : method.location,
                             diagnostics);
  schedule_reader.Read(method.schedule);
  ReadMethodEnv(m, prefix, shared, registry, method, diagnostics);

  if (method.algorithm.empty()) return method;
  if (!registry.HasAlgorithm(method.algorithm)) {
    diagnostics.Error(Where(*m.get("algorithm")),
                      prefix + "algorithm: " +
                          UnknownName("algorithm", method.algorithm, registry.AlgorithmNames()));
    return method;
  }
  SpecReader params_reader(&m, prefix, method.location, diagnostics);
  for (const std::string& key : kMethodOwnKeys) params_reader.Allow(key);
  if (!shared.defaults->empty()) params_reader.UseDefaults(shared.defaults);
  method.params = registry.ParseAlgorithm(method.algorithm, params_reader);
  return method;
}

void ReadMethods(const toml::table& root, const SharedTables& shared, const Registry& registry,
                 const SourceLocation& file_location, ExperimentSpec& spec,
                 SpecDiagnostics& diagnostics) {
  const toml::node* methods_node = root.get("method");
  if (methods_node == nullptr) {
    diagnostics.Error(file_location, "missing [[method]]: a spec runs at least one method");
    return;
  }
  if (!methods_node->is_array_of_tables()) {
    diagnostics.Error(Where(*methods_node), "method must be an array of tables ([[method]])");
    return;
  }
  std::set<std::string> names;
  const toml::array& methods = *methods_node->as_array();
  for (size_t i = 0; i < methods.size(); ++i) {
    spec.methods.push_back(
        ReadMethod(*methods.get(i)->as_table(), i, names, shared, registry, diagnostics));
  }
  shared.defaults->ReportUnused(diagnostics);
}

// --method: the methods named, in spec order; an unknown name is an error.
void SelectMethods(const SpecOptions& options, ExperimentSpec& spec) {
  if (options.methods.empty()) return;
  SpecDiagnostics diagnostics;
  std::vector<std::string> known;
  for (const MethodSpec& m : spec.methods) known.push_back(m.name);
  std::vector<MethodSpec> chosen;
  for (const MethodSpec& m : spec.methods) {
    if (std::find(options.methods.begin(), options.methods.end(), m.name) !=
        options.methods.end()) {
      chosen.push_back(m);
    }
  }
  for (const std::string& wanted : options.methods) {
    if (std::find(known.begin(), known.end(), wanted) == known.end()) {
      diagnostics.Error({"--method " + wanted, 0, 0}, UnknownName("method", wanted, known));
    }
  }
  diagnostics.ThrowIfErrors();
  spec.methods = std::move(chosen);
}

}  // namespace

ExperimentSpec ParseSpec(const std::string& text, const std::string& path,
                         const SpecOptions& options, const Registry& registry) {
  toml::table root = ParseSpecToml(text, path);
  SpecDiagnostics diagnostics;
  ResolveIncludes(root, path, diagnostics);
  diagnostics.ThrowIfErrors();
  for (const std::string& arg : options.set) ApplyOverride(root, arg, diagnostics);
  diagnostics.ThrowIfErrors();

  ExperimentSpec spec;
  spec.path = path;
  spec.source_text = text;
  spec.overrides = options.set;
  const SourceLocation file_location{path, 1, 1};
  CheckTopLevelKeys(root, diagnostics);
  ReadExperiment(root, options, file_location, spec, diagnostics);
  SharedTables shared = ReadSharedTables(root, diagnostics);
  // [defaults]: keys every method gets unless it sets them (engine/spec/spec_defaults.h).
  const SpecDefaults defaults(SubTable(root, "defaults", "", diagnostics), diagnostics);
  shared.defaults = &defaults;
  ReadMethods(root, shared, registry, file_location, spec, diagnostics);
  diagnostics.ThrowIfErrors();
  SelectMethods(options, spec);
  return spec;
}

void PreflightSpec(const ExperimentSpec& spec, const Registry& registry) {
  SpecDiagnostics diagnostics;
  for (const MethodSpec& method : spec.methods) {
    const std::string prefix = "method." + method.name + ": ";
    try {
      std::unique_ptr<ModularGoalEnv> env = registry.MakeEnv(method.env_type, *method.env, 0);
      // A rollout call holds all its episodes whole: bound the transitions it stores.
      const int64_t transitions =
          int64_t{method.schedule.episodes_per_cycle()} * env->layout().episode_steps;
      if (transitions > kMaxTransitionsPerCycle) {
        diagnostics.Error(method.location,
                          prefix + "schedule.workers x envs_per_worker x env.episode_steps = " +
                              std::to_string(transitions) + " transitions per cycle; at most " +
                              std::to_string(kMaxTransitionsPerCycle));
        continue;
      }
      const AgentContext context{*env, method.schedule, 0};
      registry.MakeAgent(method.algorithm, *method.params, context);
    } catch (const InputError& e) {
      diagnostics.Error(method.location, prefix + e.what());
    } catch (const std::bad_alloc&) {
      diagnostics.Error(method.location, prefix + "needs more memory than this machine has");
    } catch (const std::length_error& e) {
      diagnostics.Error(method.location, prefix + "a size is too large (" + e.what() + ")");
    }
  }
  diagnostics.ThrowIfErrors();
}

ExperimentSpec LoadSpec(const std::string& path, const SpecOptions& options,
                        const Registry& registry) {
  return ParseSpec(ReadSpecText(path), path, options, registry);
}

}  // namespace im3hrl::engine
