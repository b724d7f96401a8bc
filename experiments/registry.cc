#include "experiments/registry.h"

#include "algorithms/curious_agent.h"
#include "algorithms/flat_her_agent.h"
#include "algorithms/mg_me_agent.h"
#include "algorithms/random_agent.h"
#include "sim/fetch_experts.h"
#include "sim/modular_fetch_env.h"
#include "sim/point_mass_env.h"

namespace im3hrl::experiments {

engine::Registry BuildRegistry() {
  engine::Registry registry;
  registry.AddEnv<sim::PointMassConfig>("point_mass",
                                        [](const sim::PointMassConfig& config, uint64_t /*seed*/) {
                                          return std::make_unique<sim::PointMassEnv>(config);
                                        });
  registry.AddEnv<sim::ModularFetchEnvConfig>(
      "modular_fetch_arm", [](const sim::ModularFetchEnvConfig& config, uint64_t /*seed*/) {
        return std::make_unique<sim::ModularFetchEnv>(config);
      });
  registry.AddAlgorithm<algorithms::RandomAgentConfig>(
      "random",
      [](const algorithms::RandomAgentConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::RandomAgent>(config, context.env.layout());
      },
      [](const algorithms::RandomAgentConfig&) {
        return std::vector<std::string>{"stored_episodes"};
      });
  registry.AddAlgorithm<sim::FetchExpertConfig>(
      "expert",
      [](const sim::FetchExpertConfig& config, const engine::AgentContext& context) {
        // The experts read the Fetch arm's observation layout: no other env will do.
        if (dynamic_cast<const sim::ModularFetchEnv*>(&context.env) == nullptr) {
          throw engine::InputError("algorithm \"expert\" needs env type \"modular_fetch_arm\"");
        }
        return std::make_unique<sim::FetchExpert>(config, context.env.layout());
      },
      [](const sim::FetchExpertConfig&) { return sim::FetchExpert::MetricNames(); });
  registry.AddAlgorithm<algorithms::CuriousConfig>(
      "curious",
      [](const algorithms::CuriousConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::CuriousAgent>(config, context);
      },
      [](const algorithms::CuriousConfig&) { return algorithms::CuriousAgent::MetricNames(); });
  registry.AddAlgorithm<algorithms::MuvfaConfig>(
      "m_uvfa",
      [](const algorithms::MuvfaConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::CuriousAgent>(config, context);
      },
      [](const algorithms::MuvfaConfig&) { return algorithms::CuriousAgent::MetricNames(); });
  registry.AddAlgorithm<algorithms::MgMeConfig>(
      "mg_me",
      [](const algorithms::MgMeConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::MgMeAgent>(config, context);
      },
      [](const algorithms::MgMeConfig&) { return algorithms::MgMeAgent::MetricNames(); });
  registry.AddAlgorithm<algorithms::FlatHerConfig>(
      "her_ddpg_flat",
      [](const algorithms::FlatHerConfig& config, const engine::AgentContext& context) {
        return std::make_unique<algorithms::FlatHerAgent>(config, context);
      },
      [](const algorithms::FlatHerConfig&) { return algorithms::FlatHerAgent::MetricNames(); });
  return registry;
}

}  // namespace im3hrl::experiments
