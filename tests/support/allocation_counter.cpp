#include "allocation_counter.hpp"

#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
// Plain thread_locals with constant initialisers: static TLS, reading them allocates nothing.
thread_local bool armed = false;
thread_local long own_count = 0;
std::atomic<bool> every_thread{false};
std::atomic<long> every_count{0};
std::atomic<pthread_t> watched{0};
std::atomic<bool> watching{false};
std::atomic<long> watched_count{0};

void trap_if_asked() {
  static const bool trap = std::getenv("MASA_ALLOC_TRAP") != nullptr;
  if (trap) __builtin_trap();
}

inline void note_allocation() {
  if (armed) {
    ++own_count;
    trap_if_asked();
  } else if (every_thread.load(std::memory_order_relaxed)) {
    every_count.fetch_add(1, std::memory_order_relaxed);
    trap_if_asked();
  }
  if (watching.load(std::memory_order_relaxed) && pthread_equal(watched.load(std::memory_order_relaxed), pthread_self())) {
    watched_count.fetch_add(1, std::memory_order_relaxed);
    trap_if_asked();
  }
}
}  // namespace

namespace masa::test {

void start_counting_allocations(CountOn scope) {
  own_count = 0;
  every_count.store(0);
  if (scope == CountOn::every_thread) {
    every_thread.store(true);
  } else {
    armed = true;
  }
}

long stop_counting_allocations() {
  armed = false;
  every_thread.store(false);
  return own_count + every_count.load();
}

void watch_thread_allocations(pthread_t t) {
  watched_count.store(0);
  watched.store(t);
  watching.store(true);
}

long unwatch_thread_allocations() {
  watching.store(false);
  return watched_count.load();
}

}  // namespace masa::test

// Under a sanitizer its runtime owns malloc and operator new: nothing is replaced, nothing
// counted (scripts/sanitizers.sh leaves the allocation tests out).
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t n) noexcept {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) noexcept {
  note_allocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) noexcept {
  note_allocation();
  return __libc_realloc(p, n);
}
void* memalign(size_t al, size_t n) noexcept {
  note_allocation();
  return __libc_memalign(al, n);
}
void* aligned_alloc(size_t al, size_t n) noexcept {
  note_allocation();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, size_t al, size_t n) noexcept {
  note_allocation();
  void* p = __libc_memalign(al, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept { __libc_free(p); }
}

namespace {
void* allocate(std::size_t n) {
  note_allocation();
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* allocate_aligned(std::size_t n, std::align_val_t a) {
  note_allocation();
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note_allocation();
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note_allocation();
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return allocate_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocate_aligned(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif  // no sanitizer
