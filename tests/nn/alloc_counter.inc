// Counts heap allocations while `alloc_counting` is set: the global operator new and, below it,
// malloc and friends (Eigen's aligned buffers call malloc directly). Include in exactly one file
// of a test binary. The malloc family forwards to glibc's own __libc_* entry points.
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <malloc.h>
#include <new>

namespace {
std::atomic<bool> alloc_counting{false};
std::atomic<long> alloc_count{0};
// MASA_ALLOC_TRAP=1 stops at the first counted allocation (run under gdb to see who allocates).
inline void note_alloc() {
  if (alloc_counting.load(std::memory_order_relaxed)) {
    alloc_count.fetch_add(1, std::memory_order_relaxed);
    static const bool trap = std::getenv("MASA_ALLOC_TRAP") != nullptr;
    if (trap) __builtin_trap();
  }
}
}  // namespace

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t n) noexcept {
  note_alloc();
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) noexcept {
  note_alloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) noexcept {
  note_alloc();
  return __libc_realloc(p, n);
}
void* memalign(size_t al, size_t n) noexcept {
  note_alloc();
  return __libc_memalign(al, n);
}
void* aligned_alloc(size_t al, size_t n) noexcept {
  note_alloc();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, size_t al, size_t n) noexcept {
  note_alloc();
  void* p = __libc_memalign(al, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept { __libc_free(p); }
}

void* operator new(std::size_t n) {
  note_alloc();
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
