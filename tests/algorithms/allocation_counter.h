// tests/algorithms/allocation_counter.h — counts heap allocations, for steady-state allocation
// tests. It replaces malloc and friends with counting forwarders to glibc, so every allocation —
// operator new, std::vector, and Eigen's aligned_malloc, which calls std::malloc directly — is
// seen. It defines those C functions, so include it from exactly one file of a test binary, and
// give such tests their own binary: the replacement must not affect other tests.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
}

namespace im3hrl::allocation_counter {
inline std::atomic<long> allocations{0};

// Heap allocations made while running f.
template <typename F>
long CountAllocations(F&& f) {
  const long before = allocations.load();
  f();
  return allocations.load() - before;
}
}  // namespace im3hrl::allocation_counter

extern "C" {
void* malloc(size_t size) {
  im3hrl::allocation_counter::allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  im3hrl::allocation_counter::allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, size_t size) {
  im3hrl::allocation_counter::allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
void* memalign(size_t alignment, size_t size) {
  im3hrl::allocation_counter::allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }
int posix_memalign(void** out, size_t alignment, size_t size) {
  *out = memalign(alignment, size);
  return *out != nullptr ? 0 : ENOMEM;
}
}
