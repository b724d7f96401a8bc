// engine/core/exit_codes.h — the program's exit codes: 0 ok, 2 bad input (spec, command line,
// file), 1 runtime failure. Every command and benchmark returns one of these.
#pragma once

namespace im3hrl::engine {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace im3hrl::engine
