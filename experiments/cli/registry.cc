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

namespace {

// An agent built as AgentType(config, context) whose train/ series are AgentType::MetricNames().
template <typename Config, typename AgentType>
void AddLearningAgent(engine::Registry& registry, const std::string& name) {
  registry.AddAlgorithm<Config>(
      name,
      [](const Config& config, const engine::AgentContext& context) {
        return std::make_unique<AgentType>(config, context);
      },
      [](const Config&) { return AgentType::MetricNames(); }, engine::Registry::Checkpoints::kYes);
}

void AddEnvs(engine::Registry& registry) {
  registry.AddEnv<sim::fixtures::PointMassConfig>(
      "point_mass", [](const sim::fixtures::PointMassConfig& config, uint64_t /*seed*/) {
        return std::make_unique<sim::fixtures::PointMassEnv>(config);
      });
  registry.AddEnv<sim::task::ModularFetchEnvConfig>(
      "modular_fetch_arm", [](const sim::task::ModularFetchEnvConfig& config, uint64_t /*seed*/) {
        return std::make_unique<sim::task::ModularFetchEnv>(config);
      });
}

// The agents that do not learn: a random policy and the scripted Fetch experts.
void AddFixedAgents(engine::Registry& registry) {
  registry.AddAlgorithm<algorithms::agents::RandomAgentConfig>(
      "random",
      [](const algorithms::agents::RandomAgentConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::RandomAgent>(config, context.env.layout());
      },
      [](const algorithms::agents::RandomAgentConfig&) {
        return std::vector<std::string>{"stored_episodes"};
      },
      engine::Registry::Checkpoints::kYes);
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
}

// IM3HRL and its ablations: one agent, three presets (algorithms/agents/im3hrl_agent.h); its
// series depend on the config and the env's modules.
template <typename Config>
void AddIm3hrl(engine::Registry& registry, const std::string& name) {
  registry.AddAlgorithm<Config>(
      name,
      [](const Config& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::agents::Im3hrlAgent>(config, context);
      },
      [](const Config& config, const engine::EnvLayout& layout) {
        return algorithms::agents::Im3hrlAgent::MetricNames(config, layout);
      },
      engine::Registry::Checkpoints::kYes);
}

}  // namespace

engine::Registry BuildRegistry() {
  namespace agents = algorithms::agents;
  engine::Registry registry;
  AddEnvs(registry);
  AddFixedAgents(registry);
  AddLearningAgent<agents::CuriousConfig, agents::CuriousAgent>(registry, "curious");
  AddLearningAgent<agents::MuvfaConfig, agents::CuriousAgent>(registry, "m_uvfa");
  AddLearningAgent<agents::MgMeConfig, agents::MgMeAgent>(registry, "mg_me");
  AddLearningAgent<agents::FlatHerConfig, agents::FlatHerAgent>(registry, "her_ddpg_flat");
  AddIm3hrl<agents::Im3hrlConfig>(registry, "im3hrl");
  AddIm3hrl<agents::Im3hrlHerConfig>(registry, "im3hrl_her");
  AddIm3hrl<agents::MhaConfig>(registry, "mha");
  return registry;
}

}  // namespace im3hrl::experiments
