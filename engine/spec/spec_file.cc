#include "engine/spec/spec_file.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

namespace im3hrl::engine {
namespace {

// Lays `overlay` over `base`: a table in both merges key by key; anything else replaces. Moves
// the nodes (a copied toml++ node forgets where it was written).
void MergeOver(toml::table& base, toml::table&& overlay) {
  for (auto&& [key, node] : overlay) {
    toml::node* existing = base.get(key.str());
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      MergeOver(*existing->as_table(), std::move(*node.as_table()));
      continue;
    }
    node.visit([&, &k = key](auto&& value) { base.insert_or_assign(k, std::move(value)); });
  }
}

// The paths an `include` names, or an error in `diagnostics` (then none).
std::vector<std::string> IncludedPaths(const toml::node& include, SpecDiagnostics& diagnostics) {
  std::vector<std::string> paths;
  if (const auto* one = include.as_string()) {
    paths.push_back(one->get());
  } else if (const auto* list = include.as_array()) {
    for (const toml::node& item : *list) {
      if (!item.is_string()) {
        diagnostics.Error(LocationOf(item.source()), "include: each entry must be a path");
        return {};
      }
      paths.push_back(item.as_string()->get());
    }
  } else {
    diagnostics.Error(LocationOf(include.source()),
                      "include must be a path or a list of paths (\"base.toml\")");
  }
  return paths;
}

// `chain`: the files being read, outermost first; `files`: how many have been included so far.
void Resolve(toml::table& root, const std::string& path, std::vector<std::string>& chain,
             int& files, SpecDiagnostics& diagnostics) {
  const toml::node* include = root.get("include");
  if (include == nullptr) return;
  const SourceLocation where = LocationOf(include->source());
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  toml::table merged;
  for (const std::string& name : IncludedPaths(*include, diagnostics)) {
    const std::string file = (folder / name).lexically_normal().string();
    std::error_code ignored;
    const std::string identity = std::filesystem::weakly_canonical(file, ignored).string();
    if (std::find(chain.begin(), chain.end(), identity) != chain.end()) {
      diagnostics.Error(where, "include " + file + " forms a cycle (it includes itself)");
      continue;
    }
    if (static_cast<int>(chain.size()) > kMaxIncludeDepth) {
      diagnostics.Error(where,
                        "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
      continue;
    }
    if (++files > kMaxIncludedFiles) {  // a list that names a file 10^5 times must not hang
      diagnostics.Error(
          where, "a spec includes at most " + std::to_string(kMaxIncludedFiles) + " files in all");
      break;
    }
    std::string text;
    try {
      text = ReadSpecText(file);
    } catch (const InputError& e) {
      diagnostics.Error(where, std::string("cannot include it: ") + e.what());
      continue;
    }
    toml::table included = ParseSpecToml(text, file);
    chain.push_back(identity);
    Resolve(included, file, chain, files, diagnostics);
    chain.pop_back();
    MergeOver(merged, std::move(included));
  }
  root.erase("include");
  MergeOver(merged, std::move(root));
  root = std::move(merged);
}

}  // namespace

std::string ReadSpecText(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open spec file: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": cannot open spec file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open spec file: " + std::strerror(errno));
  std::string text(kMaxSpecBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError(path + ": cannot read spec file: " + std::strerror(errno));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

// The text as a TOML table: bounded in size and nesting before toml++ sees it.
toml::table ParseSpecToml(const std::string& text, const std::string& path) {
  if (text.size() > kMaxSpecBytes) {
    throw SpecError({path + ": error: " + std::to_string(text.size()) +
                     " bytes is too large for a spec (at most " + std::to_string(kMaxSpecBytes) +
                     ")"});
  }
  const std::string depth_error = CheckKeyDepth(text, path);
  if (!depth_error.empty()) throw SpecError({depth_error});
  try {
    return toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw SpecError(
        {LocationOf(e.source()).ToString() + ": error: " + std::string(e.description())});
  }
}

// The first line whose keys nest deeper than kMaxKeyDepth, as an error, or "". Counts the dots
// outside strings and comments that are not inside a number (1.5), per line: a table header or
// a dotted key is written on one line, and inline tables cannot span lines.
std::string CheckKeyDepth(std::string_view text, const std::string& source) {
  int line = 1, column = 0, dots = 0;
  char quote = 0;          // inside a '...' or "..." string
  bool multiline = false;  // inside a ''' or """ string
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      dots = 0;
      comment = false;
      if (!multiline) quote = 0;  // an unterminated string: the parser reports it
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
        ++column;
      } else if (c == quote) {
        if (!multiline) {
          quote = 0;
        } else if (text.substr(i, 3) == std::string(3, quote)) {
          quote = 0;
          multiline = false;
          i += 2;
          column += 2;
        }
      }
      continue;
    }
    if (c == '#') {
      comment = true;
    } else if (c == '"' || c == '\'') {
      quote = c;
      multiline = text.substr(i, 3) == std::string(3, c);
      if (multiline) {
        i += 2;
        column += 2;
      }
    } else if (c == '.') {
      const bool in_number = i > 0 && i + 1 < text.size() &&
                             std::isdigit(static_cast<unsigned char>(text[i - 1])) &&
                             std::isdigit(static_cast<unsigned char>(text[i + 1]));
      if (!in_number && ++dots >= kMaxKeyDepth) {
        return source + ":" + std::to_string(line) + ":" + std::to_string(column) +
               ": error: keys nest deeper than " + std::to_string(kMaxKeyDepth) +
               " levels; a spec needs at most 4";
      }
    }
  }
  return "";
}

void ResolveIncludes(toml::table& root, const std::string& path, SpecDiagnostics& diagnostics) {
  std::error_code ignored;
  std::vector<std::string> chain = {std::filesystem::weakly_canonical(path, ignored).string()};
  int files = 0;
  Resolve(root, path, chain, files, diagnostics);
}

}  // namespace im3hrl::engine
