#include "sim/placements.h"

#include <cmath>

#include "engine/check.h"

namespace im3hrl::sim {

std::vector<CubePlacement> SampleCubePlacements(const Vec3d& g0, int num_cubes, engine::Rng& rng,
                                                double range_m, double min_gap_m) {
  IM3HRL_DEMAND(range_m > min_gap_m / std::sqrt(2.0) || num_cubes == 0,
                "range " << range_m << " leaves no room outside the gap " << min_gap_m);
  std::vector<CubePlacement> out;
  for (int c = 0; c < num_cubes; ++c) {
    CubePlacement p;
    for (int attempt = 0;; ++attempt) {
      IM3HRL_DEMAND(attempt < 10000, "cannot place cube " << c << " at gap " << min_gap_m);
      p.x_m = g0[0] + rng.Uniform(-range_m, range_m);
      p.y_m = g0[1] + rng.Uniform(-range_m, range_m);
      bool ok = std::hypot(p.x_m - g0[0], p.y_m - g0[1]) >= min_gap_m;
      for (const CubePlacement& q : out)
        ok &= std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= min_gap_m;
      if (ok) break;
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace im3hrl::sim
