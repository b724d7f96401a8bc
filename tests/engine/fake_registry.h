// tests/engine/fake_registry.h — a Registry with only the fakes: env type "fake_point" (FakeEnv)
// and algorithm "fake_agent" (FakeAgent), so that spec parsing and whole runs can be tested
// without the simulator or the learners.
#pragma once

#include <memory>

#include "engine/spec/registry.h"
#include "tests/engine/fake_agent.h"
#include "tests/engine/fake_env.h"

namespace im3hrl::engine::fake {

inline Registry FakeRegistry() {
  Registry registry;
  registry.AddEnv<FakeEnvConfig>("fake_point", [](const FakeEnvConfig& config, uint64_t /*seed*/) {
    return std::make_unique<FakeEnv>(config);
  });
  registry.AddAlgorithm<FakeAgentConfig>(
      "fake_agent",
      [](const FakeAgentConfig& config, const AgentContext& context) {
        return std::make_unique<FakeAgent>(config, context.env.layout());
      },
      [](const FakeAgentConfig&) { return FakeAgent::MetricNames(); });
  return registry;
}

}  // namespace im3hrl::engine::fake
