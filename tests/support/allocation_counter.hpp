#pragma once
// Replaces the global operator new and delete with ones that count allocations. Include it in
// exactly one source file of a test binary (it defines the replacements), and read
// warpslice::testing::allocations() before and after the code under test.
#include <atomic>
#include <cstdlib>
#include <new>

namespace warpslice::testing {
inline std::atomic<long> g_allocation_count{0};
/// Allocations through operator new since the program started, on every thread.
inline long allocations() { return g_allocation_count.load(std::memory_order_relaxed); }
}  // namespace warpslice::testing

// GCC cannot see that these replace the global operator new, and calls free() on new's memory
// "mismatched"; it is not.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  warpslice::testing::g_allocation_count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
