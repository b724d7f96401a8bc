#include "engine/spec/spec_diff.h"

#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace im3hrl::engine {
namespace {

// The effective spec's lines as (key path, value) in order. Tables name their path; each
// [[method]] starts a method, named once its `name` key is read ("method 2" until then).
std::vector<std::pair<std::string, std::string>> Flatten(const std::string& toml) {
  std::vector<std::pair<std::string, std::string>> keys;
  std::istringstream in(toml);
  std::string line, table;
  int methods = 0;
  std::map<int, std::string> method_names;
  std::vector<int> method_of;  // per key: the method it belongs to (0: none)
  int method = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line == "[[method]]") {
      method = ++methods;
      table.clear();
      continue;
    }
    if (line.front() == '[' && line.back() == ']') {
      table = line.substr(1, line.size() - 2);
      if (method > 0 && table.rfind("method.", 0) == 0) {
        table = table.substr(7);
      } else if (table.rfind("method", 0) != 0) {
        method = 0;
      }
      continue;
    }
    const size_t equals = line.find(" = ");
    if (equals == std::string::npos) continue;
    const std::string key = line.substr(0, equals), value = line.substr(equals + 3);
    if (method > 0 && table.empty() && key == "name") method_names[method] = value;
    keys.emplace_back(table.empty() ? key : table + "." + key, value);
    method_of.push_back(method);
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    if (method_of[i] == 0) continue;
    const auto name = method_names.find(method_of[i]);
    keys[i].first = "method " +
                    (name != method_names.end() ? name->second : std::to_string(method_of[i])) +
                    ": " + keys[i].first;
  }
  return keys;
}

}  // namespace

std::string DescribeSpecDifference(const std::string& there, const std::string& here, int shown) {
  const auto before = Flatten(there), now = Flatten(here);
  std::map<std::string, std::string> before_values(before.begin(), before.end());
  std::map<std::string, std::string> now_values(now.begin(), now.end());
  std::vector<std::string> differences;
  for (const auto& [key, value] : now) {
    const auto was = before_values.find(key);
    if (was == before_values.end()) {
      differences.push_back(key + " is " + value + " here, not set there");
    } else if (was->second != value) {
      differences.push_back(key + " is " + was->second + " there, " + value + " here");
    }
  }
  for (const auto& [key, value] : before) {
    if (!now_values.count(key)) differences.push_back(key + " is " + value + " there, not here");
  }
  if (differences.empty()) return there == here ? "" : "the spec texts differ in layout only";
  std::string text;
  for (size_t i = 0; i < differences.size() && static_cast<int>(i) < shown; ++i) {
    text += (i > 0 ? "; " : "") + differences[i];
  }
  const size_t more = differences.size() > static_cast<size_t>(shown)
                          ? differences.size() - static_cast<size_t>(shown)
                          : 0;
  if (more > 0) {
    text += " (and " + std::to_string(more) + " more difference" + (more > 1 ? "s" : "") + ")";
  }
  return text;
}

}  // namespace im3hrl::engine
