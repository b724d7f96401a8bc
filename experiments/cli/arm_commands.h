// experiments/cli/arm_commands.h — the Fetch arm's tools: trace, render and the env benchmark.
// Each returns the process exit code (kExitOk, kExitBadInput on bad input, kExitFailure).
#pragma once

#include <string>
#include <vector>

namespace im3hrl::experiments {

struct TraceArgs {
  std::string actions;        // CSV, one row of 4 numbers per env step
  std::vector<double> cubes;  // x0, y0, x1, y1; empty: drawn from `seed`
  int seed = 0;
};
// Replays the actions from the reset state; prints a CSV row per env step to stdout.
int TraceCommand(const TraceArgs& args);

struct RenderArgs {
  std::string task = "stack";  // push, pick or stack (a scripted episode), or...
  std::string actions;         // ... a CSV of actions to replay instead
  std::string out = "episode.png";
  int seed = 0;
  int frames = 8;
  int columns = 4;
  int width = 320;
  int height = 240;
};
// Writes a contact sheet of evenly spaced frames of one episode.
int RenderCommand(const RenderArgs& args);

struct BenchEnvArgs {
  int runs = 5;
  int steps = 1000;
  std::string mujoco_model = "../shared/reference/fetch-mujoco/fetch/pick_and_place.xml";
  std::string reference_bin;  // default: fetch_mujoco_bench next to the im3hrl binary
};
// Env steps per second, ours (2 cubes) and MuJoCo 2.2.2's PickAndPlace, runs interleaved.
int BenchEnvCommand(const BenchEnvArgs& args);

}  // namespace im3hrl::experiments
