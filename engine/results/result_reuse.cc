#include "engine/results/result_reuse.h"

#include "engine/core/build_info.h"
#include "engine/core/check.h"

namespace im3hrl::engine {

bool IsReusable(const RunResults& existing, const std::string& effective_spec,
                const std::string& shard, const std::string& build, const std::string& git_state) {
  return git_state == "clean" && existing.status == Status::kComplete && existing.build == build &&
         existing.spec == effective_spec && existing.shard == shard;
}

std::string CompleteResultOfSpec(const std::string& path, const std::string& effective_spec,
                                 const std::string& shard) {
  try {
    const RunResults existing = ReadResultsIsolated(path);
    if (existing.status == Status::kComplete && existing.spec == effective_spec &&
        existing.shard == shard) {
      return existing.build;
    }
  } catch (const InputError&) {
  }
  return "";
}

bool IsCurrentResult(const std::string& path, const std::string& effective_spec,
                     const std::string& shard) {
  const std::string git_state = GetBuildInfo().git_state;
  if (git_state != "clean") return false;  // before opening the file: it cannot qualify
  try {
    return IsReusable(ReadResultsIsolated(path), effective_spec, shard, BuildFingerprint(),
                      git_state);
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace im3hrl::engine
