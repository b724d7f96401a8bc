#include "experiments/cli/command_line.h"

#include <cerrno>
#include <cstdlib>

namespace im3hrl::experiments {

CLI::Validator SeedIn(long long max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        const std::string range = "a seed is an integer in [0, " + std::to_string(max) + "]";
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
          return "\"" + text + "\" is not a seed: " + range;
        }
        errno = 0;
        const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE || value > static_cast<unsigned long long>(max)) {
          return text + " is too large: " + range;
        }
        return "";
      },
      "SEED");
}

}  // namespace im3hrl::experiments
