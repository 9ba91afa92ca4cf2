#pragma once
// Counts heap allocations in a window, for the tests that prove a 1 kHz step does not allocate
// (docs/architecture.md, "Conventions"). It replaces the global operator new and
// delete, so include it in exactly one source file of a test program.
#include <atomic>
#include <cstdlib>
#include <new>

// The replacement pair below is malloc/free on both sides; GCC cannot see that through inlining.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace amsys::test {
// Allocations counted while g_counting is true.
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

}  // namespace amsys::test

void* operator new(std::size_t size) {
  if (amsys::test::g_counting.load(std::memory_order_relaxed)) {
    amsys::test::g_allocations.fetch_add(1);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
