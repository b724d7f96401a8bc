#include "engine/spec/registry.h"

namespace im3hrl::engine {

std::vector<std::string> Registry::EnvNames() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : envs_) names.push_back(name);
  return names;
}

std::vector<std::string> Registry::AlgorithmNames() const {
  std::vector<std::string> names;
  for (const auto& [name, entry] : algorithms_) names.push_back(name);
  return names;
}

std::shared_ptr<const ParamsBase> Registry::ParseEnv(const std::string& name,
                                                     SpecReader& reader) const {
  return envs_.at(name).parse(reader);
}

std::shared_ptr<const ParamsBase> Registry::ParseAlgorithm(const std::string& name,
                                                           SpecReader& reader) const {
  return algorithms_.at(name).parse(reader);
}

std::unique_ptr<ModularGoalEnv> Registry::MakeEnv(const std::string& name, const ParamsBase& params,
                                                  uint64_t seed) const {
  return envs_.at(name).make(params, seed);
}

std::unique_ptr<Agent> Registry::MakeAgent(const std::string& name, const ParamsBase& params,
                                           const AgentContext& context) const {
  return algorithms_.at(name).make(params, context);
}

std::vector<std::string> Registry::TrainMetricNames(const std::string& name,
                                                    const ParamsBase& params,
                                                    const EnvLayout& layout) const {
  return algorithms_.at(name).metric_names(params, layout);
}

}  // namespace im3hrl::engine
