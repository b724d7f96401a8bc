#include "engine/core/parallel_for.h"

#include <exception>

#if IM3HRL_HAVE_OPENMP
#include <omp.h>
#endif

namespace im3hrl::engine {

bool HaveParallelThreads() { return IM3HRL_HAVE_OPENMP != 0; }

int UsableThreads(int requested) { return HaveParallelThreads() && requested > 1 ? requested : 1; }

void ParallelForImpl(int threads, int count, Spread spread, void (*call)(void*, int, int),
                     void* body) {
  threads = UsableThreads(threads);
  if (threads > count) threads = count;
  if (threads <= 1) {
    for (int i = 0; i < count; ++i) call(body, i, 0);
    return;
  }
#if IM3HRL_HAVE_OPENMP
  std::exception_ptr first_error;
  int first_index = count;
  auto run = [&](int i) {
    try {
      call(body, i, omp_get_thread_num());
    } catch (...) {
#pragma omp critical(im3hrl_parallel_for_error)
      if (i < first_index) {
        first_index = i;
        first_error = std::current_exception();
      }
    }
  };
  if (spread == Spread::kStatic) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int i = 0; i < count; ++i) run(i);
  } else {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int i = 0; i < count; ++i) run(i);
  }
  if (first_error) std::rethrow_exception(first_error);
#endif
}

}  // namespace im3hrl::engine
