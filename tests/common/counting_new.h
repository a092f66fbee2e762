#pragma once
// A global operator new that counts its calls, for the tests that assert a hot path allocates
// nothing. It replaces the global allocation functions, so include this header in exactly one
// translation unit of a test binary.

#include <atomic>
#include <cstdlib>
#include <new>

namespace kinetune::test_support {
inline std::atomic<long> g_allocations{0};
/// Calls of operator new (both forms) since the program started.
inline long Allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace kinetune::test_support

// GCC 12 inlines the replaced operator delete into callers where it also sees the
// new-expression, and then warns that free() meets operator new (-Wmismatched-new-delete): a
// false positive, the replacement new calls malloc. (Marking them noinline instead lets GCC
// elide a new/delete pair, which the tests' own check of the counter needs to see.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  kinetune::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer uses it): otherwise a sanitizer's own
// nothrow new meets the free() below (alloc-dealloc mismatch under scripts/sanitize).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  kinetune::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
