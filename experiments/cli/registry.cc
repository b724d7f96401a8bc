#include "experiments/cli/registry.h"

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/flat_her_agent.h"
#include "algorithms/agents/im3hrl_agent.h"
#include "algorithms/agents/mg_me_agent.h"
#include "algorithms/agents/random_agent.h"
#include "sim/fixtures/point_mass_env.h"
#include "sim/task/fetch_experts.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {

engine::Registry BuildRegistry() {
  engine::Registry registry;
  using Checkpoints = engine::Registry::Checkpoints;
  registry.AddEnv<sim::fixtures::PointMassConfig>(
      "point_mass", [](const sim::fixtures::PointMassConfig& config, uint64_t /*seed*/) {
        return std::make_unique<sim::fixtures::PointMassEnv>(config);
      });
  registry.AddEnv<sim::task::ModularFetchEnvConfig>(
      "modular_fetch_arm", [](const sim::task::ModularFetchEnvConfig& config, uint64_t /*seed*/) {
        return std::make_unique<sim::task::ModularFetchEnv>(config);
      });
  registry.AddAlgorithm<algorithms::agents::RandomAgentConfig>(
      "random",
      [](const algorithms::agents::RandomAgentConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::RandomAgent>(config, context.env.layout());
      },
      [](const algorithms::agents::RandomAgentConfig&) {
        return std::vector<std::string>{"stored_episodes"};
      },
      Checkpoints::kYes);
  registry.AddAlgorithm<sim::task::FetchExpertConfig>(
      "expert",
      [](const sim::task::FetchExpertConfig& config, const engine::AgentContext& context) {
        // The experts read the Fetch arm's observation layout: no other env will do.
        const auto* env = dynamic_cast<const sim::task::ModularFetchEnv*>(&context.env);
        if (env == nullptr) {
          throw engine::InputError("algorithm \"expert\" needs env type \"modular_fetch_arm\"");
        }
        return std::make_unique<sim::task::FetchExpert>(config, *env);
      },
      [](const sim::task::FetchExpertConfig&) { return sim::task::FetchExpert::MetricNames(); });
  registry.AddAlgorithm<algorithms::agents::CuriousConfig>(
      "curious",
      [](const algorithms::agents::CuriousConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::CuriousAgent>(config, context);
      },
      [](const algorithms::agents::CuriousConfig&) {
        return algorithms::agents::CuriousAgent::MetricNames();
      },
      Checkpoints::kYes);
  registry.AddAlgorithm<algorithms::agents::MuvfaConfig>(
      "m_uvfa",
      [](const algorithms::agents::MuvfaConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::CuriousAgent>(config, context);
      },
      [](const algorithms::agents::MuvfaConfig&) {
        return algorithms::agents::CuriousAgent::MetricNames();
      },
      Checkpoints::kYes);
  registry.AddAlgorithm<algorithms::agents::MgMeConfig>(
      "mg_me",
      [](const algorithms::agents::MgMeConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::MgMeAgent>(config, context);
      },
      [](const algorithms::agents::MgMeConfig&) {
        return algorithms::agents::MgMeAgent::MetricNames();
      },
      Checkpoints::kYes);
  registry.AddAlgorithm<algorithms::agents::FlatHerConfig>(
      "her_ddpg_flat",
      [](const algorithms::agents::FlatHerConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::FlatHerAgent>(config, context);
      },
      [](const algorithms::agents::FlatHerConfig&) {
        return algorithms::agents::FlatHerAgent::MetricNames();
      },
      Checkpoints::kYes);
  // IM3HRL and its ablations: one agent, three presets (algorithms/agents/im3hrl_agent.h).
  auto add_im3hrl = [&registry](auto preset, const std::string& name) {
    using Config = decltype(preset);
    registry.AddAlgorithm<Config>(
        name,
        [](const Config& config, const engine::AgentContext& context) {
          return std::make_unique<algorithms::agents::Im3hrlAgent>(config, context);
        },
        [](const Config& config, const engine::EnvLayout& layout) {
          return algorithms::agents::Im3hrlAgent::MetricNames(config, layout);
        },
        Checkpoints::kYes);
  };
  add_im3hrl(algorithms::agents::Im3hrlConfig{}, "im3hrl");
  add_im3hrl(algorithms::agents::Im3hrlHerConfig{}, "im3hrl_her");
  add_im3hrl(algorithms::agents::MhaConfig{}, "mha");
  return registry;
}

}  // namespace im3hrl::experiments
