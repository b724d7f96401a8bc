// engine/spec/spec_file.h — a spec file's text as a TOML table: read at most 1 MiB, its keys'
// nesting bounded before toml++ sees it (toml++ recurses once per level), and its `include`
// resolved. `include = "base.toml"` (or a list of paths, relative to the including file's
// folder) reads those specs first, in order, and lays this file over them: tables merge key by
// key, every other value (arrays, [[method]] and [[perturbation]] included) replaces the
// included one. Included files may include others (at most kMaxIncludeDepth deep and
// kMaxIncludedFiles files in all; a cycle is an error). Every key keeps the file:line:col where it
// was written, so an error in an included key names the included file.
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <string>
#include <string_view>

#include "engine/spec/spec_reader.h"

namespace im3hrl::engine {

constexpr size_t kMaxSpecBytes = size_t{1} << 20;
constexpr int kMaxKeyDepth = 32;
constexpr int kMaxIncludeDepth = 8;
constexpr int kMaxIncludedFiles = 64;  // in all, over every level

// The file's text; a missing file, a directory or an unreadable one throws InputError with the
// OS's reason. Reads at most kMaxSpecBytes + 1 bytes, so that a device that never ends
// (/dev/zero) cannot make it hang.
std::string ReadSpecText(const std::string& path);

// Throws SpecError (with the file:line:col) for text over kMaxSpecBytes, keys nesting deeper
// than kMaxKeyDepth, or bad TOML.
toml::table ParseSpecToml(const std::string& text, const std::string& path);

// The first line of `text` whose keys nest deeper than kMaxKeyDepth, as an error naming
// `source`, or "".
std::string CheckKeyDepth(std::string_view text, const std::string& source);

// Replaces the `include` key of `root` (read from `path`) by the included specs, as above.
// Problems (a value that is not a path or a list of paths, a file that cannot be read, a
// cycle, nesting too deep) go to `diagnostics` at the include's location; an included file's
// bad TOML throws SpecError naming that file.
void ResolveIncludes(toml::table& root, const std::string& path, SpecDiagnostics& diagnostics);

}  // namespace im3hrl::engine
