#include "engine/spec/spec_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "engine/spec/spec_defaults.h"

namespace im3hrl::engine {
namespace {

int EditDistance(std::string_view a, std::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string NodeTypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

std::string FormatKey(std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (bare) return std::string(key);
  std::string quoted = "\"";
  for (char c : key) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return quoted + "\"";
}

std::string FormatString(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  std::string text(buffer, result.ptr);
  // TOML floats need a '.', an exponent or both: "1" would read back as an integer.
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

std::string FormatInline(const toml::node& node);

std::string FormatArray(const toml::array& array) {
  std::string out = "[";
  for (size_t i = 0; i < array.size(); ++i) {
    out += (i ? ", " : "") + FormatInline(*array.get(i));
  }
  return out + "]";
}

std::string FormatInline(const toml::node& node) {
  if (const auto* v = node.as_string()) return FormatString(v->get());
  if (const auto* v = node.as_integer()) return std::to_string(v->get());
  if (const auto* v = node.as_floating_point()) return FormatDouble(v->get());
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = node.as_array()) return FormatArray(*v);
  if (const auto* v = node.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [key, value] : *v) {
      out += (first ? " " : ", ") + FormatKey(key.str()) + " = " + FormatInline(value);
      first = false;
    }
    return out + (first ? "}" : " }");
  }
  return "\"?\"";
}

void FormatTable(const toml::table& table, const std::string& path, std::string& out) {
  for (const auto& [key, value] : table) {
    if (value.is_table() || value.is_array_of_tables()) continue;
    out += FormatKey(key.str()) + " = " + FormatInline(value) + "\n";
  }
  for (const auto& [key, value] : table) {
    const std::string sub_path = (path.empty() ? "" : path + ".") + FormatKey(key.str());
    if (const auto* sub = value.as_table()) {
      out += "\n[" + sub_path + "]\n";
      FormatTable(*sub, sub_path, out);
    } else if (value.is_array_of_tables() && !value.as_array()->empty()) {
      for (const toml::node& item : *value.as_array()) {
        out += "\n[[" + sub_path + "]]\n";
        FormatTable(*item.as_table(), sub_path, out);
      }
    }
  }
}

}  // namespace

std::string FormatToml(const toml::table& table) {
  std::string out;
  FormatTable(table, "", out);
  return out;
}

std::string SourceLocation::ToString() const {
  if (file.rfind("--set ", 0) == 0 || line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

SourceLocation LocationOf(const toml::source_region& region) {
  SourceLocation where;
  where.file = region.path ? *region.path : std::string("<spec>");
  where.line = static_cast<int>(region.begin.line);
  where.column = static_cast<int>(region.begin.column);
  return where;
}

std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_distance = std::numeric_limits<int>::max();
  for (const std::string& candidate : candidates) {
    const int d = EditDistance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  const int allowed = std::max<int>(2, static_cast<int>(word.size()) / 3);
  return best_distance <= allowed ? best : std::string();
}

SpecError::SpecError(std::vector<std::string> messages)
    : InputError([&] {
        std::string joined;
        for (const std::string& m : messages) joined += (joined.empty() ? "" : "\n") + m;
        return joined;
      }()),
      messages_(std::move(messages)) {}

void SpecDiagnostics::Error(const SourceLocation& where, std::string_view message) {
  // Shared tables ([schedule], [env]) are read once per method: report each problem once.
  std::string line = where.ToString() + ": error: " + std::string(message);
  if (!seen_.insert(line).second) return;
  if (errors_.size() < kMaxListed) {
    errors_.push_back(std::move(line));
  } else {
    ++unlisted_;
  }
}

void SpecDiagnostics::ThrowIfErrors() const {
  if (errors_.empty()) return;
  std::vector<std::string> messages = errors_;
  if (unlisted_ > 0) messages.push_back("... and " + std::to_string(unlisted_) + " more errors");
  throw SpecError(messages);
}

SpecReader::SpecReader(std::vector<const toml::table*> layers, std::string prefix,
                       SourceLocation table_location, SpecDiagnostics& diagnostics)
    : layers_(std::move(layers)),
      prefix_(std::move(prefix)),
      table_location_(std::move(table_location)),
      diagnostics_(diagnostics) {}

const toml::node* SpecReader::DefaultFor(std::string_view key) const {
  return defaults_ != nullptr ? defaults_->Find(path_ + std::string(key)) : nullptr;
}

const toml::node* SpecReader::Find(std::string_view key) const {
  for (auto layer = layers_.rbegin(); layer != layers_.rend(); ++layer) {
    if (*layer == nullptr) continue;
    if (const toml::node* node = (*layer)->get(key)) return node;
  }
  return nullptr;
}

void SpecReader::ReportUnknownKeys() {
  const std::vector<std::string> candidates(known_.begin(), known_.end());
  for (const toml::table* layer : layers_) {
    if (layer == nullptr) continue;
    for (const auto& [key, node] : *layer) {
      if (known_.count(std::string(key.str())) != 0) continue;
      std::string message = "unknown key " + prefix_ + std::string(key.str());
      const std::string suggestion = DidYouMean(key.str(), candidates);
      if (!suggestion.empty()) message += " (did you mean " + prefix_ + suggestion + "?)";
      // A key inserted by --set has no source of its own; its value does.
      diagnostics_.Error(LocationOf(key.source().path ? key.source() : node.source()), message);
    }
  }
}

SourceLocation SpecReader::Locate(std::string_view key) const {
  // Exact key, then the longest written prefix ("shift" for "shift[1]"), then the table itself.
  std::string probe(key);
  while (!probe.empty()) {
    const auto it = locations_.find(probe);
    if (it != locations_.end()) return it->second;
    const size_t cut = probe.find_last_of(".[");
    if (cut == std::string::npos) break;
    probe.resize(cut);
  }
  return table_location_;
}

void SpecReader::TypeError(std::string_view key, const toml::node& node,
                           std::string_view expected) {
  conversion_failed_ = true;
  diagnostics_.Error(LocationOf(node.source()), prefix_ + std::string(key) + " must be " +
                                                    std::string(expected) + ", got " +
                                                    NodeTypeName(node));
}

void SpecReader::Remember(std::string_view key, const toml::node& node) {
  locations_[std::string(key)] = LocationOf(node.source());
}

namespace spec_detail {

bool Convert(const toml::node& node, bool& out) {
  if (!node.is_boolean()) return false;
  out = node.as_boolean()->get();
  return true;
}

bool Convert(const toml::node& node, int& out, std::string& range_error) {
  if (!node.is_integer()) return false;
  const int64_t v = node.as_integer()->get();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    range_error = std::to_string(v) + " does not fit a 32-bit integer";
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool Convert(const toml::node& node, int64_t& out) {
  if (!node.is_integer()) return false;
  out = node.as_integer()->get();
  return true;
}

bool Convert(const toml::node& node, double& out, std::string& range_error) {
  if (node.is_floating_point()) {
    // No key takes nan or inf: they pass range checks written as `!(x < lo)` and then poison
    // a whole run, so they are refused here, once for every key.
    const double v = node.as_floating_point()->get();
    if (!std::isfinite(v)) {
      range_error = FormatDouble(v) + " is not a finite number";
      return false;
    }
    out = v;
    return true;
  }
  if (node.is_integer()) {  // `epsilon = 1` means 1.0
    out = static_cast<double>(node.as_integer()->get());
    return true;
  }
  return false;
}

bool Convert(const toml::node& node, std::string& out, std::string& range_error) {
  if (!node.is_string()) return false;
  const std::string& v = node.as_string()->get();
  // Result files store strings as C strings: a NUL would silently cut the recorded spec.
  if (v.find('\0') != std::string::npos) {
    range_error = "a string must not contain a NUL character (\\u0000)";
    return false;
  }
  out = v;
  return true;
}

}  // namespace spec_detail
}  // namespace im3hrl::engine
