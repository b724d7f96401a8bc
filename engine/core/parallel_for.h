// engine/core/parallel_for.h — the one way work inside a trial is spread over threads (OpenMP).
// ParallelFor(threads, count, body) calls body(i, thread) once for every i in [0, count), on at
// most `threads` threads; `thread` (0 ≤ thread < threads) names the calling thread's workspace.
// Which thread runs which i is unspecified, so each i must write only outputs of its own and
// the caller combines them in index order: results then never depend on the thread count. An
// exception does not leave the parallel region: the one of the smallest i is rethrown after it.
// Nothing is allocated (unless something throws). In a build without OpenMP it is a plain loop.
#pragma once

#include <type_traits>

namespace im3hrl::engine {

// Whether this build can run a trial on several threads (OpenMP found at configure time).
bool HaveParallelThreads();
// `requested` threads where the build can use them, else 1.
int UsableThreads(int requested);

enum class Spread {
  kStatic,   // contiguous blocks of i per thread: equal items (the DDPG chunks)
  kDynamic,  // one i at a time to whichever thread is free: uneven items (episodes)
};

void ParallelForImpl(int threads, int count, Spread spread, void (*call)(void*, int, int),
                     void* body);

template <typename Body>
void ParallelFor(int threads, int count, Spread spread, Body&& body) {
  using B = std::remove_reference_t<Body>;
  ParallelForImpl(
      threads, count, spread, [](void* b, int i, int t) { (*static_cast<B*>(b))(i, t); },
      const_cast<void*>(static_cast<const void*>(&body)));
}

}  // namespace im3hrl::engine
