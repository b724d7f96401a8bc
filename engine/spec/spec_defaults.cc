#include "engine/spec/spec_defaults.h"

#include <algorithm>

namespace im3hrl::engine {
namespace {

const char* const kMethodOwnKeys[] = {"name", "algorithm", "schedule", "env"};

void Flatten(const toml::table& table, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [key, node] : table) {
    const std::string path = prefix + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      Flatten(*sub, path + ".", out);
    } else {
      out.emplace_back(path, &node);
    }
  }
}

// A dotted default ("nn.backend") fits every path that ends with it at a dot; a one-part default
// ("window") only the method's own key of that name: "batch_size" must not reach
// model.batch_size when it was meant for [schedule].
bool Fits(std::string_view path, std::string_view key) {
  if (key.find('.') == std::string_view::npos) return path == key;
  if (path.size() < key.size() || path.substr(path.size() - key.size()) != key) return false;
  return path.size() == key.size() || path[path.size() - key.size() - 1] == '.';
}

}  // namespace

SpecDefaults::SpecDefaults(const toml::table* table, SpecDiagnostics& diagnostics) {
  if (table == nullptr) return;
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  Flatten(*table, "", leaves);
  for (const auto& [path, node] : leaves) {
    const std::string first = path.substr(0, path.find('.'));
    if (std::find(std::begin(kMethodOwnKeys), std::end(kMethodOwnKeys), first) !=
        std::end(kMethodOwnKeys)) {
      diagnostics.Error(LocationOf(node->source()),
                        "defaults." + path + ": " + first +
                            " belongs to each method (or, for schedule and env, to the spec's "
                            "own [" +
                            first + "] table), not to [defaults]");
      continue;
    }
    entries_.push_back({path, node});
  }
}

const toml::node* SpecDefaults::Find(std::string_view path) const {
  const Entry* best = nullptr;
  for (const Entry& e : entries_) {
    if (Fits(path, e.path) && (best == nullptr || e.path.size() > best->path.size())) {
      best = &e;
    }
  }
  if (best == nullptr) return nullptr;
  best->used = true;
  return best->node;
}

void SpecDefaults::ReportUnused(SpecDiagnostics& diagnostics) const {
  for (const Entry& e : entries_) {
    if (e.used) continue;
    diagnostics.Error(LocationOf(e.node->source()),
                      "defaults." + e.path + ": no method has a key " + e.path +
                          (e.path.find('.') == std::string::npos
                               ? " (a one-part default names a method's own key; [schedule] and "
                                 "[env] keys go in those tables)"
                               : " or one ending in ." + e.path));
  }
}

}  // namespace im3hrl::engine
