// experiments/cli/expert_commands.h — `im3hrl experts`: success per module of the scripted experts
// (or of uniform random actions) on the Modular Goal Fetch Arm, measured with the trial loop's
// own RunEpisode, noise-free, so the numbers are what a training evaluation would report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace im3hrl::experiments {

struct ExpertsArgs {
  int episodes = 200;                // per module
  std::vector<std::string> modules;  // empty: every module of the env
  std::string policy = "expert";     // expert or random
  int64_t seed = 0;
  int distractors = 0;    // 0: the 4-module env; 4: the paper's 8-module env
  bool failures = false;  // also print each failed episode's index and final error
};
// Prints a table, then `EVAL <module> success=<rate> episodes=<n>` per module.
// Episode i of every module uses the streams ("eval", i) of the seed, so modules and policies
// are compared on the same cube placements. Returns kExitOk, or kExitBadInput.
int ExpertsCommand(const ExpertsArgs& args);

}  // namespace im3hrl::experiments
