// ParallelFor: each index once, thread ids in range, the smallest failing index's exception.
#include "engine/core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

namespace im3hrl::engine {
namespace {

TEST(ParallelFor, CallsEveryIndexOnceOnThreadsInRange) {
  for (const Spread spread : {Spread::kStatic, Spread::kDynamic}) {
    for (const int threads : {1, 2, 3, 8}) {
      const int count = 37;
      std::vector<int> calls(count, 0), thread_of(count, -1);
      ParallelFor(threads, count, spread, [&](int i, int t) {
        ++calls[i];
        thread_of[i] = t;
      });
      for (int i = 0; i < count; ++i) {
        EXPECT_EQ(calls[i], 1) << i;
        EXPECT_GE(thread_of[i], 0);
        EXPECT_LT(thread_of[i], UsableThreads(threads));
      }
    }
  }
  int runs = 0;
  ParallelFor(4, 0, Spread::kDynamic, [&](int, int) { ++runs; });
  EXPECT_EQ(runs, 0);
}

TEST(ParallelFor, RethrowsTheExceptionOfTheSmallestFailingIndexAfterAllRan) {
  for (const int threads : {1, 2, 4}) {
    std::atomic<int> ran{0};
    std::string message;
    try {
      ParallelFor(threads, 20, Spread::kDynamic, [&](int i, int) {
        ++ran;
        if (i == 7 || i == 3 || i == 15) throw std::runtime_error("index " + std::to_string(i));
      });
    } catch (const std::runtime_error& e) {
      message = e.what();
    }
    EXPECT_EQ(message, "index 3") << threads << " threads";
    // One thread stops at the first exception as a loop would; threads finish their share.
    if (UsableThreads(threads) > 1) {
      EXPECT_EQ(ran.load(), 20);
    }
  }
}

TEST(ParallelFor, UsesOneThreadWithoutOpenMp) {
  EXPECT_EQ(UsableThreads(1), 1);
  EXPECT_EQ(UsableThreads(0), 1);
  EXPECT_EQ(UsableThreads(3), HaveParallelThreads() ? 3 : 1);
}

}  // namespace
}  // namespace im3hrl::engine
