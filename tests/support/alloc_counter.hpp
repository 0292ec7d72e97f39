#pragma once
// Heap-allocation counting for the "no allocation on the hot path" tests. Include it in
// exactly one source of a test executable: it defines the process's malloc (or operator new).
// Eigen allocates with malloc, not operator new, so on glibc malloc itself is interposed
// (forwarding to __libc_malloc); under AddressSanitizer or ThreadSanitizer the sanitizer's
// allocation hooks count instead; elsewhere operator new is counted (Eigen's own malloc calls
// are then not seen). Count by setting gCounting around the code under test.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include <Eigen/Core>

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
/** Set in a helper thread of a test (an emulated controller, say) whose allocations are not
 *  the code under test's: the count is process-wide otherwise, and such a thread's start-up
 *  would land in it or not as the scheduler decides. Static TLS: no allocation to read it. */
thread_local bool tNotCounted = false;
inline void countAllocation() {
  if (gCounting.load(std::memory_order_relaxed) && !tNotCounted)
    gAllocations.fetch_add(1, std::memory_order_relaxed);
}

/** Whether the counter sees Eigen's heap allocations (the hot path's would be Eigen's): a zero
 *  count proves nothing unless this holds. Leaves the counter off and at zero. */
[[maybe_unused]] bool allocationCounterSeesEigen() {
  gAllocations = 0;
  gCounting = true;
  {
    Eigen::VectorXd probe(100);
    probe.setZero();
  }
  gCounting = false;
  const bool seen = gAllocations.load() > 0;
  gAllocations = 0;
  return seen;
}
}  // namespace

#if defined(__has_feature)
#if __has_feature(address_sanitizer) && !defined(__SANITIZE_ADDRESS__)
#define __SANITIZE_ADDRESS__ 1
#endif
#if __has_feature(thread_sanitizer) && !defined(__SANITIZE_THREAD__)
#define __SANITIZE_THREAD__ 1
#endif
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// A sanitizer owns malloc and operator new; it calls these hooks on every allocation (malloc,
// calloc, realloc, operator new alike), so the count is the same as without it.
// Declared here: GCC ships the function in libasan/libtsan but not the header that declares it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                          void (*free_hook)(const volatile void*));
namespace {
void onSanitizerMalloc(const volatile void*, std::size_t) { countAllocation(); }
void onSanitizerFree(const volatile void*) {}
[[maybe_unused]] const int gSanitizerHooks =
    __sanitizer_install_malloc_and_free_hooks(onSanitizerMalloc, onSanitizerFree);
}  // namespace
#elif defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  countAllocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  countAllocation();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  countAllocation();
  return __libc_realloc(p, n);
}
}
#else
void* operator new(std::size_t n) {
  countAllocation();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif
