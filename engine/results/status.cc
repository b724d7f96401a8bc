#include "engine/results/status.h"

#include "engine/core/check.h"
#include "engine/core/choice.h"

namespace im3hrl::engine {
namespace {

constexpr Choice<Status> kStatusNames[] = {
    {"running", Status::kRunning}, {"complete", Status::kComplete}, {"failed", Status::kFailed}};

}  // namespace

const char* StatusName(Status status) {
  for (const Choice<Status>& c : kStatusNames) {
    if (c.value == status) return c.name.data();
  }
  return "?";
}

Status ParseStatus(std::string_view name, const std::string& where) {
  for (const Choice<Status>& c : kStatusNames) {
    if (c.name == name) return c.value;
  }
  throw InputError(where + ": status \"" + std::string(name) +
                   "\" is none of running, complete, failed");
}

}  // namespace im3hrl::engine
