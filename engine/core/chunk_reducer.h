// engine/core/chunk_reducer.h — the deterministic sum of per-worker-chunk results that every
// learner's update needs. A minibatch of W worker chunks (the paper's workers) gives, per chunk,
// a few float vectors (gradients, say) and a few double scalars (loss sums); their sums are
// taken in worker order, elementwise, so the bits are those of one thread in one process however
// the chunks are spread over threads (ParallelFor) and over the ranks of a Team (each rank
// computes its block of chunks; the ranks of a machine share them in memory, each summing a
// slice, and machines pass each other only the sum so far; or, without shared memory, every
// rank gathers every chunk through AllGatherBlocks).
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <memory>
#include <type_traits>
#include <vector>

#include "engine/core/team.h"

namespace im3hrl::engine {

// A non-owning reference to a callable, valid while the callable lives: passing a lambda to
// Reduce neither copies it nor allocates (updates allocate nothing once warmed up).
template <typename Signature>
class FunctionRef;
template <typename R, typename... Args>
class FunctionRef<R(Args...)> {
 public:
  template <typename F, typename = std::enable_if_t<!std::is_same_v<std::decay_t<F>, FunctionRef>>>
  FunctionRef(F&& f)  // NOLINT(google-explicit-constructor): a lambda argument converts
      : object_(const_cast<void*>(static_cast<const void*>(&f))),
        call_([](void* object, Args... args) -> R {
          return (*static_cast<std::remove_reference_t<F>*>(object))(args...);
        }) {}
  R operator()(Args... args) const { return call_(object_, args...); }

 private:
  void* object_;
  R (*call_)(void*, Args...);
};

class ChunkReducer {
 public:
  // `sizes`: floats of each vector a chunk gives (none: scalars only, e.g. statistics of work
  // that stays where it was done); `scalars`: doubles a chunk gives.
  ChunkReducer(std::vector<Eigen::Index> sizes, int scalars);
  // A copy shares nothing: it makes shared memory of its own at its first shared reduction.
  ChunkReducer(const ChunkReducer& other) : ChunkReducer(other.sizes_, other.scalars_) {}
  ChunkReducer& operator=(const ChunkReducer& other);
  ChunkReducer(ChunkReducer&&) noexcept;
  ChunkReducer& operator=(ChunkReducer&&) noexcept;
  ~ChunkReducer();

  // Computes chunk `chunk` on thread `thread` (< threads): its vectors into the buffers
  // `vector(thread, v)` returns and its scalars into `scalars` (zeroed by the caller's code).
  using Compute = FunctionRef<void(int thread, int chunk, double* scalars)>;
  using Vector = FunctionRef<const float*(int thread, int v)>;

  // Runs `compute` for the chunks this process owns (all of them, or its rank's block) on up to
  // `threads` threads and writes sum[v] = Σ_w vector v of chunk w (worker order) into `sums[v]`
  // on every rank; chunk_scalars() then holds every chunk's scalars. `threads` counts the
  // workspaces `compute` may use (thread < threads). With a team of one (or none) and one
  // thread the chunks are added as each ends, without keeping them: the same additions.
  void Reduce(int workers, int threads, Team* team, Compute compute, Vector vector,
              std::initializer_list<float*> sums);
  // Chunk w's scalar k after Reduce, for every chunk.
  double chunk_scalar(int w, int k) const { return chunk_scalars_[size_t(w) * scalars_ + k]; }

 private:
  static constexpr size_t kMaxVectors = 8;
  struct Shared;                               // memory the team's ranks share
  bool SharedChunks(int workers, Team* team);  // false: the team shares no memory
  struct Columns {
    int first, last;  // the chunks [first, last)
    bool onto;        // added to the sum of the chunks before them
  };
  void SumRange(int workers, int threads, int v, Eigen::Index begin, Eigen::Index end,
                Columns columns, const float* chunks, float* out) const;
  void ReduceSerially(int workers, Compute compute, Vector vector, float* const* sums);
  void ChunkBuffers(int workers, bool in_memory, float** chunks);
  void SumInSharedMemory(int workers, int threads, Team* team, int first, int last,
                         float* const* chunks, float* const* sums);
  void Exchange(int workers, Team* team, float* const* chunks);
  void ExchangeBlocks(int workers, Team* team, void* data, size_t bytes_per_chunk);

  std::vector<Eigen::Index> sizes_;
  int scalars_;
  std::vector<double> chunk_scalars_;
  Eigen::MatrixXf chunks_;  // this process's copy of every chunk's vectors, vector after vector
  std::vector<size_t> block_bytes_;  // ExchangeBlocks' sizes per rank
  std::unique_ptr<Shared> shared_;
};

}  // namespace im3hrl::engine
