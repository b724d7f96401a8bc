#include "engine/core/check.h"

#include <cstdio>
#include <cstdlib>

namespace im3hrl::engine {

ConfigError::ConfigError(std::string key, std::string value, std::string problem)
    : InputError(key + " = " + value + ": " + problem),
      key_(std::move(key)),
      value_(std::move(value)),
      problem_(std::move(problem)) {}

void DemandFailed(const char* file, int line, const char* condition, const std::string& details) {
  std::fprintf(stderr, "%s:%d: internal error: IM3HRL_DEMAND(%s) failed: %s\n", file, line,
               condition, details.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace im3hrl::engine
