#include "experiments/cli/arm_commands.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>

#include "engine/core/check.h"
#include "engine/core/rng.h"
#include "experiments/bench/median.h"
#include "experiments/cli/command_line.h"
#include "experiments/cli/commands.h"
#include "sim/arm/fetch_arm.h"
#include "sim/task/modular_fetch_env.h"
#include "sim/task/placements.h"
#include "sim/tools/action_csv.h"
#include "sim/tools/render.h"
#include "sim/tools/scripted.h"

namespace im3hrl::experiments {
namespace {

using sim::arm::Action;

constexpr int kMaxRenderSide = 8192;
constexpr int64_t kMaxRenderPixels = int64_t{1} << 26;  // 192 MiB of RGB
using sim::arm::ArmState;
using sim::arm::FetchArm;

// The Modular Goal Fetch Arm's reset distribution with its default ranges.
std::vector<sim::arm::CubePlacement> ResetPlacements(const sim::arm::FetchArm& arm, int num_cubes,
                                                     engine::Rng& rng) {
  const sim::task::ModularFetchConfig reset;
  return sim::task::SampleCubePlacements(arm.initial_grip_position(), num_cubes,
                                         reset.object_range_m, reset.min_separation_m, rng);
}

// --cubes x0,y0,x1,y1 (validated against the table), or the env's reset distribution.
std::vector<sim::arm::CubePlacement> Placements(const sim::arm::FetchArm& arm,
                                                const std::vector<double>& cubes, int seed) {
  if (cubes.empty()) {
    engine::Rng rng(seed, "trace.placements");
    return ResetPlacements(arm, arm.num_cubes(), rng);
  }
  if (static_cast<int>(cubes.size()) != 2 * arm.num_cubes()) {
    throw engine::InputError("--cubes needs " + std::to_string(2 * arm.num_cubes()) +
                             " numbers (x0,y0,x1,y1), got " + std::to_string(cubes.size()));
  }
  const sim::arm::TableConfig& t = arm.config().table;
  std::vector<sim::arm::CubePlacement> out;
  for (int c = 0; c < arm.num_cubes(); ++c) {
    const double x = cubes[2 * c], y = cubes[2 * c + 1];
    const double margin = arm.config().cube_half_size_m;
    if (std::abs(x - t.center_m[0]) > t.half_extent_m[0] - margin ||
        std::abs(y - t.center_m[1]) > t.half_extent_m[1] - margin) {
      throw engine::InputError("--cubes: cube " + std::to_string(c) + " at (" + std::to_string(x) +
                               ", " + std::to_string(y) + ") is not on the table");
    }
    out.push_back({x, y, 0});
  }
  return out;
}

void PrintTraceRow(int step, const sim::arm::ArmState& s) {
  const sim::arm::ArmObservation& o = s.observation;
  std::printf("%d,%.4f,%.6f,%.6f,%.6f,%.6f", step, s.time_s, o.grip_position_m[0],
              o.grip_position_m[1], o.grip_position_m[2], o.finger_opening_m());
  for (const sim::arm::CubeKinematics& c : o.cubes) {
    std::printf(",%.6f,%.6f,%.6f", c.position_m[0], c.position_m[1], c.position_m[2]);
  }
  std::printf("\n");
}

// The scripted episode the render command shows; returns every state, the reset first.
std::vector<sim::arm::ArmState> ScriptedEpisode(sim::arm::FetchArm& arm, const std::string& task,
                                                int seed) {
  engine::Rng rng(seed, "render.placements");
  sim::arm::ArmState s = arm.Reset(ResetPlacements(arm, 2, rng));
  std::unique_ptr<sim::tools::ScriptedController> controller;
  if (task == "push") {
    engine::Rng goals(seed, "render.push_goal");
    controller = std::make_unique<sim::tools::PushController>(
        arm.config(), 0, sim::task::SamplePushGoal(s.observation, 0, goals));
  } else if (task == "pick") {
    controller = std::make_unique<sim::tools::PickAndHoldController>(
        arm.config(), 0, arm.cube_rest_height_m() + 0.1);
  } else if (task == "stack") {
    controller = std::make_unique<sim::tools::StackController>(arm.config(), 0, 1, 25);
  } else {
    throw engine::InputError("--task must be push, pick or stack, not \"" + task + "\"");
  }
  std::vector<sim::arm::ArmState> states = {s};
  for (int k = 0; k < 600 && !controller->done(); ++k) {
    arm.Step(controller->Act(s.observation), s);
    states.push_back(s);
  }
  return states;
}

double TimeOurs(sim::arm::FetchArm& arm, int steps, uint64_t seed) {
  engine::Rng actions(seed, "bench.actions");
  sim::arm::ArmState s;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    if (k % 50 == 0) {  // an episode reset every 50 steps, as in training
      engine::Rng placements(seed, "bench.placements", k);
      s = arm.Reset(ResetPlacements(arm, 2, placements));
    }
    const sim::arm::Action a = {actions.Uniform(-1, 1), actions.Uniform(-1, 1),
                                actions.Uniform(-1, 1), actions.Uniform(-1, 1)};
    arm.Step(a, s);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return steps / seconds;
}

// Full env steps of the paper's 8-module env (4 achievable + 4 distractors): the arm step, the
// distractor walk and the 64-D observation; a Reset every 50 steps, as in training.
double TimeModularEnv(sim::task::ModularFetchEnv& env, int steps, uint64_t seed) {
  engine::Rng actions(seed, "bench.actions");
  std::vector<float> obs(env.layout().obs_dim);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    if (k % 50 == 0) {
      engine::Rng reset(seed, "bench.reset", k);
      env.Reset(reset, 0, obs.data());
    }
    float a[4];
    for (float& v : a) v = static_cast<float>(actions.Uniform(-1, 1));
    env.Step(a, obs.data());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return steps / seconds;
}

sim::task::ModularFetchEnvConfig EightModules() {
  sim::task::ModularFetchEnvConfig config;
  config.task.modules = {"reach",      "push",       "pick_place", "stack",
                         "distractor", "distractor", "distractor", "distractor"};
  return config;
}

// Runs the MuJoCo program once; returns its env steps per second, or a negative number.
double TimeReference(const BenchEnvArgs& args, const std::string& bin, int run) {
  const std::string command = "'" + bin + "' --model '" + args.mujoco_model + "' --steps " +
                              std::to_string(args.steps) + " --seed " + std::to_string(run);
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char line[512] = "";
  double rate = -1;
  while (std::fgets(line, sizeof(line), pipe) != nullptr) {
    std::sscanf(line, "env_steps_per_s=%lf", &rate);
  }
  return pclose(pipe) == 0 ? rate : -1;
}

std::string SelfDirectory() {
  char path[4096];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return ".";
  const std::string exe(path, n);
  return exe.substr(0, exe.find_last_of('/'));
}

}  // namespace

int TraceCommand(const TraceArgs& args) {
  try {
    const std::vector<sim::arm::Action> actions = sim::tools::ReadActionsCsv(args.actions);
    sim::arm::FetchArm arm;
    sim::arm::ArmState s = arm.Reset(Placements(arm, args.cubes, args.seed));
    std::printf("step,time_s,grip_x,grip_y,grip_z,finger_opening");
    for (int c = 0; c < arm.num_cubes(); ++c) std::printf(",cube%d_x,cube%d_y,cube%d_z", c, c, c);
    std::printf("\n");
    PrintTraceRow(0, s);  // the reset state
    for (size_t k = 0; k < actions.size(); ++k) {
      arm.Step(actions[k], s);
      PrintTraceRow(static_cast<int>(k + 1), s);
    }
  } catch (const engine::InputError& e) {
    std::cerr << "im3hrl trace: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "im3hrl trace: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

int RenderCommand(const RenderArgs& args) {
  try {
    if (args.frames < 1 || args.columns < 1 || args.width < 16 || args.height < 16) {
      throw engine::InputError("--frames, --columns must be ≥ 1 and --width, --height ≥ 16");
    }
    // Upper bounds too: the contact sheet is allocated whole (3 bytes a pixel).
    if (args.width > kMaxRenderSide || args.height > kMaxRenderSide || args.frames > 1000) {
      throw engine::InputError("--width " + std::to_string(args.width) + " --height " +
                               std::to_string(args.height) + " --frames " +
                               std::to_string(args.frames) + ": --width and --height must be ≤ " +
                               std::to_string(kMaxRenderSide) + " and --frames ≤ 1000");
    }
    const int64_t pixels = int64_t{args.width} * args.height * args.frames;
    if (pixels > kMaxRenderPixels) {
      throw engine::InputError("--frames x --width x --height = " + std::to_string(pixels) +
                               " pixels; at most " + std::to_string(kMaxRenderPixels));
    }
    sim::arm::FetchArm arm;
    std::vector<sim::arm::ArmState> states;
    if (!args.actions.empty()) {
      const std::vector<sim::arm::Action> actions = sim::tools::ReadActionsCsv(args.actions);
      engine::Rng rng(args.seed, "render.placements");
      states.push_back(arm.Reset(ResetPlacements(arm, 2, rng)));
      for (const sim::arm::Action& a : actions) {
        states.push_back(states.back());
        arm.Step(a, states.back());
      }
    } else {
      states = ScriptedEpisode(arm, args.task, args.seed);
    }
    sim::tools::RenderOptions options;
    options.width = args.width;
    options.height = args.height;
    std::vector<sim::tools::RgbImage> frames;
    const int n = std::min<int>(args.frames, states.size());
    for (int i = 0; i < n; ++i) {
      const size_t k = n == 1 ? states.size() - 1 : i * (states.size() - 1) / (n - 1);
      frames.push_back(sim::tools::RenderFrame(arm, states[k], options));
    }
    sim::tools::WritePng(args.out, sim::tools::ContactSheet(frames, args.columns));
    std::cerr << "wrote " << args.out << ": " << n << " frames of " << states.size() - 1
              << " env steps\n";
  } catch (const engine::InputError& e) {
    std::cerr << "im3hrl render: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "im3hrl render: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

int BenchEnvCommand(const BenchEnvArgs& args) {
  if (args.runs < 1 || args.steps < 50) {
    std::cerr << "im3hrl bench env: --runs must be ≥ 1 and --steps ≥ 50\n";
    return kExitBadInput;
  }
  const std::string bin =
      args.reference_bin.empty() ? SelfDirectory() + "/fetch_mujoco_bench" : args.reference_bin;
  const bool have_reference = access(bin.c_str(), X_OK) == 0;
  // The default reference is optional (scripts/install-bench-deps.sh); one named on the
  // command line is not, and neither is its model.
  if (!have_reference && !args.reference_bin.empty()) {
    std::cerr << "im3hrl bench env: --reference-bin " << bin << ": " << std::strerror(errno)
              << "\n";
    return kExitBadInput;
  }
  if (have_reference && access(args.mujoco_model.c_str(), R_OK) != 0) {
    std::cerr << "im3hrl bench env: --mujoco-model " << args.mujoco_model << ": "
              << std::strerror(errno) << "\n";
    return kExitBadInput;
  }
  if (!have_reference) std::cerr << "no MuJoCo reference program at " << bin << "\n";
  sim::arm::FetchArm arm;
  sim::task::ModularFetchEnv modular(EightModules());
  TimeOurs(arm, 100, 999);  // warm-up: page in the code, settle the allocator
  TimeModularEnv(modular, 100, 999);
  std::vector<double> ours, modular_rates, reference;
  std::printf("run  ours steps/s  8-module env steps/s  MuJoCo steps/s\n");
  for (int run = 0; run < args.runs; ++run) {
    ours.push_back(TimeOurs(arm, args.steps, run));
    modular_rates.push_back(TimeModularEnv(modular, args.steps, run));
    char reference_column[32] = "             -";
    if (have_reference) {
      const double r = TimeReference(args, bin, run);
      if (r <= 0) {
        std::cerr << "im3hrl bench env: the reference program " << bin
                  << " failed or printed no env_steps_per_s\n";
        return kExitFailure;
      }
      reference.push_back(r);
      std::snprintf(reference_column, sizeof(reference_column), "%14.1f", r);
    }
    std::printf("%3d  %12.1f  %20.1f  %s\n", run, ours.back(), modular_rates.back(),
                reference_column);
  }
  const double o = Median(ours), m = Median(modular_rates), r = Median(reference);
  if (r > 0) {
    std::printf(
        "median: ours %.1f env steps/s (%.1f us per env step), MuJoCo 2.2.2 %.1f (%.1f us)\n", o,
        1e6 / o, r, 1e6 / r);
  } else {
    std::printf("median: ours %.1f env steps/s (%.1f us per env step), no MuJoCo reference\n", o,
                1e6 / o);
  }
  std::printf(
      "median: 8-module sim::task::ModularFetchEnv %.1f env steps/s (%.1f us per env step)\n", m,
      1e6 / m);
  if (r > 0) {
    std::printf("BENCH env_steps_per_s ours=%.1f reference=%.1f ratio=%.2f unit=steps/s\n", o, r,
                o / r);
    std::printf("BENCH env_step_us ours=%.1f reference=%.1f ratio=%.2f unit=us\n", 1e6 / o, 1e6 / r,
                o / r);
    std::printf("BENCH modular_env_steps_per_s ours=%.1f reference=%.1f ratio=%.2f unit=steps/s\n",
                m, r, m / r);
  } else {
    std::printf("BENCH env_steps_per_s ours=%.1f reference=- ratio=- unit=steps/s\n", o);
    std::printf("BENCH modular_env_steps_per_s ours=%.1f reference=- ratio=- unit=steps/s\n", m);
  }
  return kExitOk;
}

}  // namespace im3hrl::experiments

namespace im3hrl::experiments {

void AddArmCommands(CLI::App& app, CLI::App& bench, CommandList& commands) {
  auto trace_args = std::make_shared<TraceArgs>();
  CLI::App* trace = app.add_subcommand("trace", "replay actions on the Fetch arm, print a CSV");
  trace->add_option("--actions", trace_args->actions, "CSV, 4 numbers per env step")->required();
  trace->add_option("--cubes", trace_args->cubes, "cube positions x0,y0,x1,y1")->delimiter(',');
  trace->add_option("--seed", trace_args->seed, "placements seed when --cubes is not given")
      ->check(SeedIn(std::numeric_limits<int>::max()));
  commands.emplace_back(trace, [trace_args] { return TraceCommand(*trace_args); });

  auto render_args = std::make_shared<RenderArgs>();
  CLI::App* render = app.add_subcommand("render", "draw an episode of the Fetch arm to a PNG");
  render->add_option("--task", render_args->task, "scripted episode: push, pick or stack");
  render->add_option("--actions", render_args->actions, "replay this action CSV instead");
  render->add_option("--out", render_args->out, "PNG file");
  render->add_option("--seed", render_args->seed, "placements seed")
      ->check(SeedIn(std::numeric_limits<int>::max()));
  render->add_option("--frames", render_args->frames, "frames in the contact sheet");
  render->add_option("--columns", render_args->columns, "frames per row");
  render->add_option("--width", render_args->width, "frame width in pixels");
  render->add_option("--height", render_args->height, "frame height in pixels");
  commands.emplace_back(render, [render_args] { return RenderCommand(*render_args); });

  auto env_args = std::make_shared<BenchEnvArgs>();
  CLI::App* env = bench.add_subcommand("env", "Fetch env steps/s, ours vs MuJoCo 2.2.2");
  env->add_option("--runs", env_args->runs, "interleaved runs; medians are reported");
  env->add_option("--steps", env_args->steps, "env steps per run");
  env->add_option("--mujoco-model", env_args->mujoco_model, "PickAndPlace XML");
  env->add_option("--reference-bin", env_args->reference_bin, "fetch_mujoco_bench path");
  commands.emplace_back(env, [env_args] { return BenchEnvCommand(*env_args); });
}

}  // namespace im3hrl::experiments
