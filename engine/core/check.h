// engine/core/check.h — the three kinds of checks.
// Bad user input (spec, CLI, files) throws an InputError subclass that says what to fix;
// a broken engine invariant aborts with file:line and the values (IM3HRL_DEMAND, always on);
// expensive debugging checks use IM3HRL_ASSERT and are compiled out of Release builds.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace im3hrl::engine {

// Any error caused by what the user gave us. The CLI maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration value that fails validation. `key` is the full spec key ("schedule.workers");
// the spec reader prefixes the message with the file:line:col where that key was written.
class ConfigError : public InputError {
 public:
  ConfigError(std::string key, std::string value, std::string problem);
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string key_;
  std::string value_;
  std::string problem_;
};

// Formats a value for an error message ("0.5", "\"abc\"", "[1, 2]").
template <typename T>
std::string FormatValue(const T& value) {
  std::ostringstream out;
  if constexpr (std::is_convertible_v<const T&, std::string_view>) {
    out << '"' << std::string_view(value) << '"';
  } else if constexpr (std::is_same_v<T, bool>) {
    out << (value ? "true" : "false");
  } else {
    out << value;
  }
  return out.str();
}

// Throws ConfigError(key, value, problem) unless `ok`.
template <typename T>
void Require(bool ok, std::string_view key, const T& value, std::string_view problem) {
  if (!ok) throw ConfigError(std::string(key), FormatValue(value), std::string(problem));
}

[[noreturn]] void DemandFailed(const char* file, int line, const char* condition,
                               const std::string& details);

}  // namespace im3hrl::engine

// An engine invariant: a failure is a bug, never bad input. Always checked.
#define IM3HRL_DEMAND(condition, details)                                                         \
  do {                                                                                            \
    if (!(condition)) {                                                                           \
      std::ostringstream im3hrl_demand_stream;                                                    \
      im3hrl_demand_stream << details;                                                            \
      ::im3hrl::engine::DemandFailed(__FILE__, __LINE__, #condition, im3hrl_demand_stream.str()); \
    }                                                                                             \
  } while (false)

#ifdef NDEBUG
#define IM3HRL_ASSERT(condition, details) \
  do {                                    \
  } while (false)
#else
#define IM3HRL_ASSERT(condition, details) IM3HRL_DEMAND(condition, details)
#endif
