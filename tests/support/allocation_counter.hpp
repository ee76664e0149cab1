#pragma once
// The tests' one heap-allocation counter. Linking the masa_test_allocation_counter object
// library replaces, for the whole test binary, the global operator new/delete (every form)
// and the C allocation functions (malloc, calloc, realloc, memalign, aligned_alloc,
// posix_memalign, free; forwarded to glibc's __libc_* entry points), so allocations made by
// Eigen, libsvm, FFTW or the C library count as well as C++ ones.
//
// Counting is armed per thread: an allocation counts only when the thread making it is armed
// (start_counting_allocations) or watched (watch_thread_allocations, for a thread the test does
// not run on, such as JACK's process thread). Other threads — gtest's, a worker's — do not
// count, unless the count was started for every thread (a worker the test cannot name).
//
// MASA_ALLOC_TRAP=1 stops at the first counted allocation (run under gdb to see who allocates).
#include <pthread.h>

namespace masa::test {

enum class CountOn { calling_thread, every_thread };

// Arms the calling thread (or every thread) and zeroes the count.
void start_counting_allocations(CountOn scope = CountOn::calling_thread);
// Disarms; returns the allocations counted since the start.
long stop_counting_allocations();

// Counts the allocations made on thread `t` from now on (zeroing that count).
void watch_thread_allocations(pthread_t t);
// Stops watching; returns the allocations the watched thread made.
long unwatch_thread_allocations();

}  // namespace masa::test
