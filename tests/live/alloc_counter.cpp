// Global operator new/delete that count allocations made on one watched thread. In a file of
// their own so the compiler cannot inline them into gtest's new/delete pairs.
#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

std::atomic<unsigned long> g_watched{0};
std::atomic<uint64_t> g_watched_allocs{0};

void* operator new(size_t n) {
  const unsigned long w = g_watched.load(std::memory_order_relaxed);
  if (w != 0 && static_cast<unsigned long>(pthread_self()) == w) g_watched_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
