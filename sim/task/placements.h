// sim/task/placements.h — seeded cube placements and push goals on the Fetch arm's table.
// SampleCubePlacements is the Modular Goal Fetch Arm's reset distribution (modular-fetch-arm.md
// §4), the one sampler for the env's reset and for the arm tools: each cube at
// g0_xy + U(−range, range)², redrawn while it is closer than `min_gap_m` to g0 or to any cube
// placed before it.
#pragma once

#include <vector>

#include "engine/core/rng.h"
#include "sim/arm/fetch_arm.h"

namespace im3hrl::sim::task {

// Throws engine::InputError after 100 000 rejected draws for one cube: a valid config can ask
// for ranges in which the rule is (nearly) impossible to satisfy.
std::vector<arm::CubePlacement> SampleCubePlacements(const arm::Vec3d& g0, int num_cubes,
                                                     double range_m, double min_gap_m,
                                                     engine::Rng& rng);

// A goal `distance_m` from cube `cube` in a seeded direction such that the goal and the
// pusher's approach stay inside the comfortably reachable part of the table (x 1.15–1.50,
// y 0.55–0.95) and the path keeps 8 cm from every other cube.
arm::Vec3d SamplePushGoal(const arm::ArmObservation& obs, int cube, engine::Rng& rng,
                          double distance_m = 0.1);

}  // namespace im3hrl::sim::task
