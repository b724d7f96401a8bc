#include "engine/core/chunk_reducer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "engine/core/rng.h"

namespace im3hrl::engine {
namespace {

// Chunk w's vectors: values of very different magnitudes, so that another summation order would
// change the low bits.
std::vector<float> ChunkVector(int w, int v, Eigen::Index size) {
  Rng rng(7, "chunk", static_cast<uint64_t>(w * 10 + v));
  std::vector<float> out(size);
  for (float& x : out) x = static_cast<float>(rng.Normal() * (w % 3 == 0 ? 1e4 : 1e-3));
  return out;
}

// The sums in worker order at every thread count are the serial ones bit for bit, and every
// chunk's scalars come back, for worker counts that do and do not divide among the threads.
TEST(ChunkReducer, SumsInWorkerOrderWhateverTheThreads) {
  const std::vector<Eigen::Index> sizes = {37, 1000};
  for (int workers : {1, 2, 5, 19}) {
    std::vector<std::vector<float>> want(sizes.size());
    for (size_t v = 0; v < sizes.size(); ++v) {
      want[v] = ChunkVector(0, static_cast<int>(v), sizes[v]);
      for (int w = 1; w < workers; ++w) {
        const std::vector<float> c = ChunkVector(w, static_cast<int>(v), sizes[v]);
        for (Eigen::Index i = 0; i < sizes[v]; ++i) want[v][i] += c[i];
      }
    }
    for (int threads : {1, 2, 3, 4}) {
      ChunkReducer reducer(sizes, 2);
      std::vector<std::vector<float>> buffers(threads * sizes.size());
      std::vector<float> a(sizes[0]), b(sizes[1]);
      reducer.Reduce(
          workers, threads, nullptr,
          [&](int t, int w, double* scalars) {
            for (size_t v = 0; v < sizes.size(); ++v) {
              buffers[t * sizes.size() + v] = ChunkVector(w, static_cast<int>(v), sizes[v]);
            }
            scalars[0] = w;
            scalars[1] = 0.5 * w;
          },
          [&](int t, int v) { return buffers[t * sizes.size() + v].data(); }, {a.data(), b.data()});
      EXPECT_EQ(std::memcmp(a.data(), want[0].data(), sizeof(float) * a.size()), 0)
          << workers << " workers, " << threads << " threads";
      EXPECT_EQ(std::memcmp(b.data(), want[1].data(), sizeof(float) * b.size()), 0)
          << workers << " workers, " << threads << " threads";
      for (int w = 0; w < workers; ++w) {
        EXPECT_EQ(reducer.chunk_scalar(w, 0), w);
        EXPECT_EQ(reducer.chunk_scalar(w, 1), 0.5 * w);
      }
    }
  }
}

// No vectors at all (FGRS's per-chunk statistics): every chunk computed once, its scalars back.
TEST(ChunkReducer, ScalarsOnlyComeBackForEveryChunk) {
  for (int threads : {1, 2, 3}) {
    ChunkReducer reducer({}, 3);
    std::vector<int> computed(5, 0);
    reducer.Reduce(
        5, threads, nullptr,
        [&](int, int w, double* scalars) {
          ++computed[w];
          for (int k = 0; k < 3; ++k) scalars[k] = 10.0 * w + k;
        },
        [](int, int) -> const float* { return nullptr; }, {});
    for (int w = 0; w < 5; ++w) {
      EXPECT_EQ(computed[w], 1) << w;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(reducer.chunk_scalar(w, k), 10.0 * w + k);
    }
  }
}

}  // namespace
}  // namespace im3hrl::engine
