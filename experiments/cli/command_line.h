// experiments/cli/command_line.h — how each subcommand joins the program's command line: an
// Add<X>Commands function beside the command's code binds its options to its own arguments and
// lists what runs it; main() parses and runs the one that was given.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace im3hrl::experiments {

// The subcommands in the order they were added, each with what runs it (its exit code).
using CommandList = std::vector<std::pair<CLI::App*, std::function<int()>>>;

// A seed: a decimal integer in [0, max]. CLI11 alone clamps an int64 beyond 2^63 - 1 silently
// and words a negative one as a 309-digit double range.
CLI::Validator SeedIn(long long max);

// `command_line` is the whole invocation, recorded in result files.
void AddRunCommands(CLI::App& app, const std::string& command_line, CommandList& commands);
void AddFileCommands(CLI::App& app, CommandList& commands);  // inspect, evaluate, version
// The `bench` group and its learners' benchmarks; returns the group for other benches.
CLI::App& AddBenchCommands(CLI::App& app, CommandList& commands);
void AddArmCommands(CLI::App& app, CLI::App& bench, CommandList& commands);  // trace, render, env
void AddExpertsCommand(CLI::App& app, CommandList& commands);

}  // namespace im3hrl::experiments
