// engine/spec/registry.h — binds spec names to environment types and algorithms.
// engine/ knows neither sim/ nor algorithms/: experiments/ registers each env type and algorithm
// with its config struct and a factory. The spec parser reads a config through the registry
// (validated, type-erased as ParamsBase), and the trial loop builds envs and agents from it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/agent.h"
#include "engine/core/modular_goal_env.h"
#include "engine/core/schedule.h"
#include "engine/spec/spec_reader.h"

namespace im3hrl::engine {

// A validated config of some registered type, written back to TOML for the result file.
class ParamsBase {
 public:
  virtual ~ParamsBase() = default;
  virtual void Write(toml::table& out) const = 0;
};

template <typename Config>
class Params final : public ParamsBase {
 public:
  Config config;
  void Write(toml::table& out) const override { SpecWriter(out).Write(config); }
};

class Registry {
 public:
  using ParseFn = std::function<std::shared_ptr<const ParamsBase>(SpecReader&)>;
  using EnvMakeFn = std::function<std::unique_ptr<ModularGoalEnv>(const ParamsBase&, uint64_t)>;
  using AgentMakeFn = std::function<std::unique_ptr<Agent>(const ParamsBase&, const AgentContext&)>;
  using MetricNamesFn =
      std::function<std::vector<std::string>(const ParamsBase&, const EnvLayout&)>;

  template <typename Config>
  void AddEnv(const std::string& name,
              std::function<std::unique_ptr<ModularGoalEnv>(const Config&, uint64_t seed)> make) {
    envs_[name] = {ParseAs<Config>(), [make](const ParamsBase& p, uint64_t seed) {
                     return make(static_cast<const Params<Config>&>(p).config, seed);
                   }};
  }

  // `metric_names` lists the train/ series the agent writes (known before any agent exists,
  // because a result file's datasets are all created before SWMR writing starts).
  // Whether an algorithm's agents implement Agent::ArchiveState (checkpoints and --resume).
  enum class Checkpoints { kNo, kYes };

  template <typename Config>
  void AddAlgorithm(const std::string& name,
                    std::function<std::unique_ptr<Agent>(const Config&, const AgentContext&)> make,
                    std::function<std::vector<std::string>(const Config&)> metric_names,
                    Checkpoints checkpoints = Checkpoints::kNo) {
    algorithms_[name] = {checkpoints == Checkpoints::kYes, ParseAs<Config>(),
                         [make](const ParamsBase& p, const AgentContext& c) {
                           return make(static_cast<const Params<Config>&>(p).config, c);
                         },
                         [metric_names](const ParamsBase& p, const EnvLayout&) {
                           return metric_names(static_cast<const Params<Config>&>(p).config);
                         }};
  }
  // The same, for agents whose train/ series depend on the env (one per module, say).
  template <typename Config>
  void AddAlgorithm(
      const std::string& name,
      std::function<std::unique_ptr<Agent>(const Config&, const AgentContext&)> make,
      std::function<std::vector<std::string>(const Config&, const EnvLayout&)> metric_names,
      Checkpoints checkpoints = Checkpoints::kNo) {
    algorithms_[name] = {checkpoints == Checkpoints::kYes, ParseAs<Config>(),
                         [make](const ParamsBase& p, const AgentContext& c) {
                           return make(static_cast<const Params<Config>&>(p).config, c);
                         },
                         [metric_names](const ParamsBase& p, const EnvLayout& layout) {
                           return metric_names(static_cast<const Params<Config>&>(p).config,
                                               layout);
                         }};
  }

  bool HasEnv(const std::string& name) const { return envs_.count(name) != 0; }
  bool HasAlgorithm(const std::string& name) const { return algorithms_.count(name) != 0; }
  bool Checkpointable(const std::string& algorithm) const {
    return algorithms_.at(algorithm).checkpointable;
  }
  std::vector<std::string> EnvNames() const;
  std::vector<std::string> AlgorithmNames() const;

  std::shared_ptr<const ParamsBase> ParseEnv(const std::string& name, SpecReader& reader) const;
  std::shared_ptr<const ParamsBase> ParseAlgorithm(const std::string& name,
                                                   SpecReader& reader) const;
  std::unique_ptr<ModularGoalEnv> MakeEnv(const std::string& name, const ParamsBase& params,
                                          uint64_t seed) const;
  std::unique_ptr<Agent> MakeAgent(const std::string& name, const ParamsBase& params,
                                   const AgentContext& context) const;
  std::vector<std::string> TrainMetricNames(const std::string& name, const ParamsBase& params,
                                            const EnvLayout& layout) const;

 private:
  template <typename Config>
  static ParseFn ParseAs() {
    return [](SpecReader& reader) {
      auto params = std::make_shared<Params<Config>>();
      reader.Read(params->config);
      return std::shared_ptr<const ParamsBase>(params);
    };
  }

  struct EnvEntry {
    ParseFn parse;
    EnvMakeFn make;
  };
  struct AlgorithmEntry {
    bool checkpointable = false;
    ParseFn parse;
    AgentMakeFn make;
    MetricNamesFn metric_names;
  };
  std::map<std::string, EnvEntry> envs_;
  std::map<std::string, AlgorithmEntry> algorithms_;
};

}  // namespace im3hrl::engine
