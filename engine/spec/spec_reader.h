// engine/spec/spec_reader.h — typed reading of TOML tables into plain config structs.
// A config struct lists its fields once, in `template <class V> void Visit(V& v)`, calling
// v("key", field) or v("key", field, kRequired). SpecReader runs that visitor over a TOML table:
// it converts and type-checks each value, remembers where it was written, rejects keys the
// struct does not know ("did you mean ...?"), then calls the struct's Validate() and attaches
// the file:line:col of the offending key to any ConfigError. SpecWriter runs the same visitor
// the other way, producing the fully explicit TOML that result files record.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/visit.h"

namespace im3hrl::engine {

class SpecDefaults;

struct SourceLocation {
  std::string file;  // the spec path, or "--set KEY=VALUE" for command-line overrides
  int line = 0;
  int column = 0;
  std::string ToString() const;  // "file:line:col", or just the --set argument
};

SourceLocation LocationOf(const toml::source_region& region);

// The closest candidate within a small edit distance, or "" if none is close.
std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates);

// All problems found in one spec; the CLI prints them and exits 2.
class SpecError : public InputError {
 public:
  explicit SpecError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

// Collects errors across a whole spec so that the user sees every problem at once.
class SpecDiagnostics {
 public:
  void Error(const SourceLocation& where, std::string_view message);
  bool ok() const { return errors_.empty(); }
  void ThrowIfErrors() const;  // throws SpecError

  // Beyond this many, problems are counted, not listed: a spec of 10^5 unknown keys must not
  // take quadratic time or bury the first error.
  static constexpr size_t kMaxListed = 50;

 private:
  std::vector<std::string> errors_;
  std::set<std::string, std::less<>> seen_;
  size_t unlisted_ = 0;
};

class SpecReader {
 public:
  // Reads from `layers`, later layers overriding earlier ones (a method's [schedule] overrides
  // the spec's); null layers are absent tables. `prefix` names the table in messages
  // ("schedule.", "method.CURIOUS.").
  SpecReader(std::vector<const toml::table*> layers, std::string prefix,
             SourceLocation table_location, SpecDiagnostics& diagnostics);
  SpecReader(const toml::table* table, std::string prefix, SourceLocation table_location,
             SpecDiagnostics& diagnostics)
      : SpecReader(std::vector<const toml::table*>{table}, std::move(prefix),
                   std::move(table_location), diagnostics) {}

  // Reads every field of `config`, rejects unknown keys, then validates.
  // A value that could not be converted leaves its default in place; validating that default
  // would only add a misleading second error, so Validate() runs only when all converted.
  template <typename Config>
  void Read(Config& config) {
    config.Visit(*this);
    ReportUnknownKeys();
    if (!conversion_failed_) ValidateConfig(config);
  }
  bool conversion_failed() const { return conversion_failed_; }

  // Visitor entry point for scalar, string, list and nested-struct fields.
  template <typename T>
  void operator()(std::string_view key, T& field, bool required = false);
  // A choice field (engine/core/visit.h): the spec's name into the enum; another name is an
  // error at the key, naming the choices.
  template <typename Enum, size_t N>
  void operator()(std::string_view key, Enum& field, const Choice<Enum> (&choices)[N]);

  // Keys this table (and its nested tables) does not set come from `defaults` (the spec's
  // [defaults], engine/spec/spec_defaults.h), looked up by their path below this table.
  void UseDefaults(const SpecDefaults* defaults) { defaults_ = defaults; }
  // Marks a key as handled elsewhere, so that it is not reported as unknown.
  void Allow(std::string_view key) { known_.insert(std::string(key)); }
  void ReportUnknownKeys();

  // A nested table's Validate() runs again inside its parent's: once the nested reader has
  // reported its error where the key was written, the same error comes back to each enclosing
  // level under the nested key ("precision", not "nn.precision") at a guessed location. Such
  // an error (a key this level never read) is not reported again.
  template <typename Config>
  void ValidateConfig(const Config& config) {
    try {
      config.Validate();
    } catch (const ConfigError& e) {
      validation_failed_ = true;
      if (nested_invalid_ && locations_.find(e.key()) == locations_.end()) return;
      diagnostics_.Error(Locate(e.key()), prefix_ + e.what());
    } catch (const InputError& e) {
      validation_failed_ = true;
      if (nested_invalid_) return;
      diagnostics_.Error(table_location_, prefix_ + e.what());
    }
  }

  // The value of `key` in the topmost layer that has it, or null.
  const toml::node* Find(std::string_view key) const;
  const std::string& prefix() const { return prefix_; }
  const SourceLocation& table_location() const { return table_location_; }
  SpecDiagnostics& diagnostics() { return diagnostics_; }
  // Where a (relative) key was written; the table's own location if it was not.
  SourceLocation Locate(std::string_view key) const;

 private:
  template <typename T>
  void ReadNested(std::string_view key, const toml::node& node, T& field);
  template <typename T>
  void ReadNestedTable(std::string_view key, const toml::table& table,
                       const SourceLocation& location, bool inherit_defaults, T& field);
  const toml::node* DefaultFor(std::string_view key) const;
  void TypeError(std::string_view key, const toml::node& node, std::string_view expected);
  void Remember(std::string_view key, const toml::node& node);

  std::vector<const toml::table*> layers_;
  std::string prefix_;
  SourceLocation table_location_;
  SpecDiagnostics& diagnostics_;
  std::set<std::string> known_;
  std::map<std::string, SourceLocation, std::less<>> locations_;
  bool conversion_failed_ = false;
  bool validation_failed_ = false;  // this level's Validate() threw
  bool nested_invalid_ = false;     // a nested table's did (and reported it)
  const SpecDefaults* defaults_ = nullptr;
  std::string path_;  // this table's key path below the defaults' root ("high_level.ddpg.")
};

class SpecWriter {
 public:
  explicit SpecWriter(toml::table& out) : out_(out) {}
  template <typename Config>
  void Write(const Config& config) {
    const_cast<Config&>(config).Visit(*this);  // Visit only reads fields when writing
  }
  template <typename T>
  void operator()(std::string_view key, T& field, bool required = false);
  template <typename Enum, size_t N>
  void operator()(std::string_view key, Enum& field, const Choice<Enum> (&choices)[N]) {
    out_.insert_or_assign(key, std::string(ChoiceName(field, choices)));
  }

 private:
  toml::table& out_;
};

// TOML text of a table: scalars first, then sub-tables and arrays of tables; floating-point
// values in their shortest round-trip form (0.4, not 0.40000000000000002).
std::string FormatToml(const toml::table& table);

// ---- implementation details (templates) ----

namespace spec_detail {

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {
  using Element = T;
};

template <typename T>
constexpr bool kIsScalar = std::is_same_v<T, bool> || std::is_integral_v<T> ||
                           std::is_floating_point_v<T> || std::is_same_v<T, std::string>;

// Converts one TOML node to a scalar; returns false (leaving `out`) if the type does not fit.
// A value of the right type that is still unusable (an int beyond 32 bits, a number that is not
// finite, a string holding NUL) sets `range_error` and returns false.
bool Convert(const toml::node& node, bool& out);
bool Convert(const toml::node& node, int& out, std::string& range_error);
bool Convert(const toml::node& node, int64_t& out);
bool Convert(const toml::node& node, double& out, std::string& range_error);
bool Convert(const toml::node& node, std::string& out, std::string& range_error);

template <typename T>
const char* TypeName() {
  if constexpr (std::is_same_v<T, bool>)
    return "a boolean";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "a number";
  else if constexpr (std::is_same_v<T, std::string>)
    return "a string";
  else
    return "a table";
}

template <typename T>
bool ConvertScalar(const toml::node& node, T& out, std::string& range_error) {
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double> ||
                std::is_same_v<T, std::string>) {
    return Convert(node, out, range_error);
  } else {
    (void)range_error;
    return Convert(node, out);
  }
}

template <typename T>
void WriteScalar(toml::table& out, std::string_view key, const T& value) {
  if constexpr (std::is_same_v<T, int>) {
    out.insert_or_assign(key, static_cast<int64_t>(value));
  } else {
    out.insert_or_assign(key, value);
  }
}

template <typename T>
void AppendScalar(toml::array& out, const T& value) {
  if constexpr (std::is_same_v<T, int>) {
    out.push_back(static_cast<int64_t>(value));
  } else {
    out.push_back(value);
  }
}

}  // namespace spec_detail

template <typename T>
void SpecReader::operator()(std::string_view key, T& field, bool required) {
  known_.insert(std::string(key));
  using namespace spec_detail;
  constexpr bool kNestedTable = !kIsScalar<T> && !IsVector<T>::value;
  const toml::node* node = Find(key);
  const toml::node* fallback = kNestedTable ? nullptr : DefaultFor(key);  // marks it used
  if (node == nullptr) node = fallback;
  if (node == nullptr) {
    if constexpr (kNestedTable) {
      if (defaults_ != nullptr) {  // the defaults may reach into a table the method leaves out
        static const toml::table kEmpty;
        ReadNestedTable(key, kEmpty, table_location_, true, field);
        return;
      }
    }
    if (required) {
      diagnostics_.Error(table_location_, "missing required key " + prefix_ + std::string(key));
    }
    return;
  }
  Remember(key, *node);
  if constexpr (kIsScalar<T>) {
    std::string range_error;
    if (!ConvertScalar(*node, field, range_error)) {
      if (!range_error.empty()) {
        conversion_failed_ = true;
        diagnostics_.Error(LocationOf(node->source()),
                           prefix_ + std::string(key) + ": " + range_error);
      } else {
        TypeError(key, *node, TypeName<T>());
      }
    }
  } else if constexpr (IsVector<T>::value) {
    using E = typename IsVector<T>::Element;
    const toml::array* array = node->as_array();
    if (array == nullptr) {
      TypeError(key, *node, "an array");
      return;
    }
    T values;
    for (size_t i = 0; i < array->size(); ++i) {
      const toml::node& item = *array->get(i);
      const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
      E value{};
      if constexpr (kIsScalar<E>) {
        std::string range_error;
        if (!ConvertScalar(item, value, range_error)) {
          if (!range_error.empty()) {
            conversion_failed_ = true;
            diagnostics_.Error(LocationOf(item.source()), prefix_ + item_key + ": " + range_error);
          } else {
            TypeError(item_key, item, TypeName<E>());
          }
          return;
        }
        locations_[item_key] = LocationOf(item.source());
      } else {
        ReadNested(item_key, item, value);
      }
      values.push_back(std::move(value));
    }
    field = std::move(values);
  } else {
    ReadNested(key, *node, field);
  }
}

template <typename Enum, size_t N>
void SpecReader::operator()(std::string_view key, Enum& field, const Choice<Enum> (&choices)[N]) {
  std::string name(ChoiceName(field, choices));
  const bool failed_before = conversion_failed_;
  (*this)(key, name);  // as a string field: its type checked and its location remembered
  if (conversion_failed_ && !failed_before) return;
  for (const Choice<Enum>& c : choices) {
    if (c.name == name) {
      field = c.value;
      return;
    }
  }
  std::string names;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) names += i + 1 == N ? " or " : ", ";
    names += FormatValue(choices[i].name);
  }
  // The field keeps a valid value, so Validate() still runs and reports the config's other
  // problems too (as when choices were validated there).
  diagnostics_.Error(Locate(key),
                     prefix_ + std::string(key) + " = " + FormatValue(name) + ": must be " + names);
}

template <typename T>
void SpecReader::ReadNested(std::string_view key, const toml::node& node, T& field) {
  const toml::table* sub = node.as_table();
  if (sub == nullptr) {
    TypeError(key, node, "a table");
    return;
  }
  // An array's tables ("key[3]") have no path the defaults could name.
  const bool inherit = key.find('[') == std::string_view::npos;
  ReadNestedTable(key, *sub, LocationOf(node.source()), inherit, field);
}

template <typename T>
void SpecReader::ReadNestedTable(std::string_view key, const toml::table& table,
                                 const SourceLocation& location, bool inherit_defaults, T& field) {
  SpecReader reader(&table, prefix_ + std::string(key) + ".", location, diagnostics_);
  if (inherit_defaults) {
    reader.defaults_ = defaults_;
    reader.path_ = path_ + std::string(key) + ".";
  }
  reader.Read(field);
  conversion_failed_ |= reader.conversion_failed_;
  nested_invalid_ |= reader.validation_failed_ || reader.nested_invalid_;
  for (const auto& [k, where] : reader.locations_) locations_[std::string(key) + "." + k] = where;
}

template <typename T>
void SpecWriter::operator()(std::string_view key, T& field, bool /*required*/) {
  using namespace spec_detail;
  if constexpr (kIsScalar<T>) {
    WriteScalar(out_, key, field);
  } else if constexpr (IsVector<T>::value) {
    using E = typename IsVector<T>::Element;
    toml::array array;
    for (auto& item : field) {
      if constexpr (kIsScalar<E>) {
        AppendScalar(array, item);
      } else {
        toml::table sub;
        SpecWriter(sub).Write(item);
        array.push_back(std::move(sub));
      }
    }
    out_.insert_or_assign(key, std::move(array));
  } else {
    toml::table sub;
    SpecWriter(sub).Write(field);
    out_.insert_or_assign(key, std::move(sub));
  }
}

}  // namespace im3hrl::engine
