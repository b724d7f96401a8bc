// experiments/bench/median.h — the median the benchmarks report: the upper middle of an even count,
// -1 for none (a figure that was not measured); MedianMillis times a call that way.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace im3hrl::experiments {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

// Median over `repetitions` of one call's time in ms, after one warm-up call.
template <typename F>
inline double MedianMillis(F&& f, int repetitions) {
  f();
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    f();
    times.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
  }
  return Median(times);
}

}  // namespace im3hrl::experiments
