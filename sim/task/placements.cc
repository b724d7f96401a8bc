#include "sim/task/placements.h"

#include <cmath>

#include "engine/check.h"

namespace im3hrl::sim::task {

std::vector<arm::CubePlacement> SampleCubePlacements(const arm::Vec3d& g0, int num_cubes,
                                                     engine::Rng& rng, double range_m,
                                                     double min_gap_m) {
  IM3HRL_DEMAND(range_m > min_gap_m / std::sqrt(2.0) || num_cubes == 0,
                "range " << range_m << " leaves no room outside the gap " << min_gap_m);
  std::vector<arm::CubePlacement> out;
  for (int c = 0; c < num_cubes; ++c) {
    arm::CubePlacement p;
    for (int attempt = 0;; ++attempt) {
      IM3HRL_DEMAND(attempt < 10000, "cannot place cube " << c << " at gap " << min_gap_m);
      p.x_m = g0[0] + rng.Uniform(-range_m, range_m);
      p.y_m = g0[1] + rng.Uniform(-range_m, range_m);
      bool ok = std::hypot(p.x_m - g0[0], p.y_m - g0[1]) >= min_gap_m;
      for (const arm::CubePlacement& q : out)
        ok &= std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= min_gap_m;
      if (ok) break;
    }
    out.push_back(p);
  }
  return out;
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
