// A counting global operator new for the tests that prove a path allocates nothing. Include it
// in exactly one source of a test binary (it replaces the global operators), never under
// AddressSanitizer, which owns the allocator.
#pragma once

// the replaced operators pair malloc with free; GCC cannot see that through inlining
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdlib>
#include <new>

namespace skymbd::testing_alloc {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

/// Counts the allocations made while it lives.
struct Counting {
  Counting() {
    g_allocations = 0;
    g_counting = true;
  }
  ~Counting() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};
}  // namespace skymbd::testing_alloc

void* operator new(std::size_t n) {
  if (skymbd::testing_alloc::g_counting.load(std::memory_order_relaxed))
    skymbd::testing_alloc::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
