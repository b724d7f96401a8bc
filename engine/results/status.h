// engine/results/status.h — where a run or a trial stands, as its result file records it (the
// attribute holds the name: "running", "complete" or "failed").
#pragma once

#include <string>
#include <string_view>

namespace im3hrl::engine {

enum class Status { kRunning, kComplete, kFailed };

const char* StatusName(Status status);
// The status a file names; InputError naming `where` and the value for any other name.
Status ParseStatus(std::string_view name, const std::string& where);

}  // namespace im3hrl::engine
