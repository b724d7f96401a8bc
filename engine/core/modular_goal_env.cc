#include "engine/core/modular_goal_env.h"

#include "engine/core/check.h"

namespace im3hrl::engine {

int EnvLayout::goal_dim() const {
  int total = 0;
  for (const ModuleInfo& m : modules) total += m.goal_dim;
  return total;
}

int EnvLayout::goal_offset(int module) const {
  IM3HRL_DEMAND(module >= 0 && module < num_modules(), "module " << module);
  int offset = 0;
  for (int i = 0; i < module; ++i) offset += modules[i].goal_dim;
  return offset;
}

void ModularGoalEnv::TrackGoal(int /*module*/, const float* /*obs*/, float* /*goal*/) const {}

}  // namespace im3hrl::engine
