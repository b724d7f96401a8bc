// sim/tools/action_csv.h — reading env actions from CSV: one row per env step, 4 numbers
// (Δx, Δy, Δz, gripper). Blank lines and lines starting with '#' are skipped; the first line may
// be a header whose fields are all non-numeric. Values are used as given (Step clips them).
// Bad input throws engine::InputError naming the file, the line and what is wrong; so does a
// file without a single action row (empty, header only), a directory or an unreadable file.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "sim/arm/arm_state.h"

namespace im3hrl::sim::tools {

std::vector<arm::Action> ReadActionsCsv(const std::string& path);
// `source` names the stream in error messages.
std::vector<arm::Action> ParseActionsCsv(std::istream& in, const std::string& source);

}  // namespace im3hrl::sim::tools
