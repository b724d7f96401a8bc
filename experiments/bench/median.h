// experiments/bench/median.h — the median the benchmarks report: the upper middle of an even count,
// -1 for none (a figure that was not measured).
#pragma once

#include <algorithm>
#include <vector>

namespace im3hrl::experiments {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

}  // namespace im3hrl::experiments
