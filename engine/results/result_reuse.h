// engine/results/result_reuse.h — when `run --reuse` may keep an existing result file instead of
// rerunning: a complete run of exactly this effective spec by exactly this build, made from a
// clean checkout ("dirty" does not say which uncommitted change made the file, so no file made
// by a dirty build, or read by one, counts as current). A shard (`run --shard i/n`) holds only
// its trials: it stands only for the same shard ("" = the whole run), never for the whole.
#pragma once

#include <string>

#include "engine/results/result_reader.h"

namespace im3hrl::engine {

// The policy on a file already read: `build` and `git_state` describe the build asking
// (BuildFingerprint() and BuildInfo::git_state for this one).
bool IsReusable(const RunResults& existing, const std::string& effective_spec,
                const std::string& shard, const std::string& build, const std::string& git_state);

// IsReusable for the file at `path` and this build; false for a file that cannot be read as a
// result file.
bool IsCurrentResult(const std::string& path, const std::string& effective_spec,
                     const std::string& shard);

// The looser policy of `run --reuse-any-build`, for a study carried over several sittings and
// commits: a complete run of exactly this effective spec, whichever build wrote it (the file
// names its build; a later build that adds a spec key changes the effective spec, so its
// files do not match). Returns that build's fingerprint, or "" if the file does not qualify.
std::string CompleteResultOfSpec(const std::string& path, const std::string& effective_spec,
                                 const std::string& shard);

}  // namespace im3hrl::engine
