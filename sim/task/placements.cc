#include "sim/task/placements.h"

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "engine/core/check.h"

namespace im3hrl::sim::task {

std::vector<arm::CubePlacement> SampleCubePlacements(const arm::Vec3d& g0, int num_cubes,
                                                     double range_m, double min_gap_m,
                                                     engine::Rng& rng) {
  const Eigen::Vector2d g0_xy(g0[0], g0[1]);
  std::vector<Eigen::Vector2d> placed;
  for (int c = 0; c < num_cubes; ++c) {
    Eigen::Vector2d xy;
    bool ok;
    int attempts = 0;
    do {
      if (++attempts > 100000) {
        throw engine::InputError("cannot place " + std::to_string(num_cubes) +
                                 " cubes within object_range_m = " + std::to_string(range_m) +
                                 " of g0, " + std::to_string(min_gap_m) +
                                 " m (min_separation_m) from it and from each other");
      }
      xy.x() = g0_xy.x() + rng.Uniform(-range_m, range_m);
      xy.y() = g0_xy.y() + rng.Uniform(-range_m, range_m);
      // Eigen's norm, not std::hypot: the env's resets, and so every recorded result, use it.
      ok = (xy - g0_xy).norm() >= min_gap_m;
      for (const Eigen::Vector2d& other : placed) ok = ok && (xy - other).norm() >= min_gap_m;
    } while (!ok);
    placed.push_back(xy);
  }
  std::vector<arm::CubePlacement> placements;
  for (const Eigen::Vector2d& xy : placed) placements.push_back({xy.x(), xy.y(), 0.0});
  return placements;
}

arm::Vec3d SamplePushGoal(const arm::ArmObservation& obs, int cube, engine::Rng& rng,
                          double distance_m) {
  const arm::Vec3d& start = obs.cubes[cube].position_m;
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double angle = rng.Uniform(0, 2 * M_PI);
    const arm::Vec3d goal = {start[0] + distance_m * std::cos(angle),
                             start[1] + distance_m * std::sin(angle), start[2]};
    bool ok = goal[0] > 1.15 && goal[0] < 1.5 && goal[1] > 0.55 && goal[1] < 0.95;
    // From 7 cm behind the start (where the pusher descends) to the goal.
    for (double t = -0.7; t <= 1.01 && ok; t += 0.1) {
      const double x = start[0] + t * (goal[0] - start[0]);
      const double y = start[1] + t * (goal[1] - start[1]);
      for (size_t c = 0; c < obs.cubes.size(); ++c) {
        if (static_cast<int>(c) == cube) continue;
        ok &= std::hypot(x - obs.cubes[c].position_m[0], y - obs.cubes[c].position_m[1]) > 0.08;
      }
    }
    if (ok) return goal;
  }
  IM3HRL_DEMAND(false,
                "no push goal for cube " << cube << " at (" << start[0] << ", " << start[1] << ")");
  return start;
}

}  // namespace im3hrl::sim::task
