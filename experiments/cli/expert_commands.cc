#include "experiments/cli/expert_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "algorithms/agents/random_agent.h"
#include "engine/core/check.h"
#include "engine/core/episode.h"
#include "engine/run/trial_runner.h"
#include "experiments/cli/command_line.h"
#include "experiments/cli/commands.h"
#include "sim/task/fetch_experts.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {
namespace {

// The modules to evaluate, as indices into the env's layout.
std::vector<int> SelectModules(const engine::EnvLayout& layout,
                               const std::vector<std::string>& names) {
  std::vector<int> selected;
  if (names.empty()) {
    for (int m = 0; m < layout.num_modules(); ++m) selected.push_back(m);
    return selected;
  }
  for (const std::string& name : names) {
    int found = -1;
    std::string known;
    for (int m = 0; m < layout.num_modules(); ++m) {
      if (layout.modules[m].name == name) found = m;
      known += (m ? ", " : "") + layout.modules[m].name;
    }
    if (found < 0) {
      throw engine::InputError("--modules: no module \"" + name + "\" in this env (" + known + ")");
    }
    if (std::find(selected.begin(), selected.end(), found) != selected.end()) {
      throw engine::InputError("--modules: \"" + name + "\" is listed twice");
    }
    selected.push_back(found);
  }
  return selected;
}

// |achieved − goal| of the module's slot at the last step (the first goal_dim values of ag).
double FinalError(const engine::EnvLayout& layout, const engine::Episode& e, int module) {
  const engine::ModuleInfo& info = layout.modules[module];
  const float* ag = e.ag.data() + static_cast<size_t>(e.steps) * layout.ag_dim + info.ag_offset;
  const float* goal = e.goal.data() + static_cast<size_t>(e.steps - 1) * layout.goal_dim() +
                      layout.goal_offset(module);
  double sum = 0;
  for (int i = 0; i < info.goal_dim; ++i) sum += (double(ag[i]) - goal[i]) * (ag[i] - goal[i]);
  return std::sqrt(sum);
}

}  // namespace

int ExpertsCommand(const ExpertsArgs& args) {
  try {
    if (args.episodes < 1) {
      throw engine::InputError("--episodes must be at least 1, got " +
                               std::to_string(args.episodes));
    }
    if (args.policy != "expert" && args.policy != "random") {
      throw engine::InputError("--policy must be expert or random, got \"" + args.policy + "\"");
    }
    if (args.distractors != 0 && args.distractors != 4) {
      throw engine::InputError("--distractors must be 0 (4 modules) or 4 (8 modules), got " +
                               std::to_string(args.distractors));
    }
    sim::task::ModularFetchEnvConfig config;
    config.task.modules = {"reach", "push", "pick_place", "stack"};
    config.task.modules.insert(config.task.modules.end(), args.distractors, "distractor");
    sim::task::ModularFetchEnv env(config);
    const engine::EnvLayout& layout = env.layout();
    const std::vector<int> modules = SelectModules(layout, args.modules);
    std::unique_ptr<engine::Agent> agent;
    if (args.policy == "expert") {
      agent = std::make_unique<sim::task::FetchExpert>(sim::task::FetchExpertConfig{}, env);
    } else {
      agent = std::make_unique<algorithms::agents::RandomAgent>(
          algorithms::agents::RandomAgentConfig{}, layout);
    }

    const uint64_t seed = static_cast<uint64_t>(args.seed);
    std::printf("policy %s, %d modules, %d episodes per module, seed %lld\n", args.policy.c_str(),
                layout.num_modules(), args.episodes, static_cast<long long>(args.seed));
    std::printf("%-12s %9s %8s %16s\n", "module", "successes", "rate", "mean error (m)");
    std::vector<int> successes;
    engine::Episode episode;
    for (int m : modules) {
      int wins = 0;
      double error_sum = 0;
      for (int i = 0; i < args.episodes; ++i) {
        engine::RunEpisode(env, *agent, m, engine::ActMode::kExploit, seed, "eval", i, 0, episode);
        wins += episode.success ? 1 : 0;
        const double error = FinalError(layout, episode, m);
        error_sum += error;
        if (args.failures && !episode.success) {
          std::printf("  failed %s episode %d: final error %.4f m\n",
                      layout.modules[m].name.c_str(), i, error);
        }
      }
      successes.push_back(wins);
      std::printf("%-12s %9d %8.3f %16.4f\n", layout.modules[m].name.c_str(), wins,
                  double(wins) / args.episodes, error_sum / args.episodes);
      std::fflush(stdout);
    }
    for (size_t k = 0; k < modules.size(); ++k) {
      std::printf("EVAL %s success=%.4f episodes=%d\n", layout.modules[modules[k]].name.c_str(),
                  double(successes[k]) / args.episodes, args.episodes);
    }
  } catch (const engine::InputError& e) {
    std::cerr << "im3hrl experts: " << e.what() << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace im3hrl::experiments

namespace im3hrl::experiments {

void AddExpertsCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<ExpertsArgs>();
  CLI::App* experts =
      app.add_subcommand("experts", "success per module of the scripted experts (or random)");
  experts->add_option("--episodes", args->episodes, "episodes per module");
  experts->add_option("--modules", args->modules, "modules to run (default: all)")->delimiter(',');
  experts->add_option("--policy", args->policy, "expert or random");
  experts->add_option("--seed", args->seed, "root seed of the episodes' streams")
      ->check(SeedIn(std::numeric_limits<int64_t>::max()));
  experts->add_option("--distractors", args->distractors, "0 (4 modules) or 4 (8)");
  experts->add_flag("--failures", args->failures, "list the failed episodes");
  commands.emplace_back(experts, [args] { return ExpertsCommand(*args); });
}

}  // namespace im3hrl::experiments
