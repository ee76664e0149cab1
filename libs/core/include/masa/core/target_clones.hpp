#pragma once
// MASA_TARGET_CLONES("avx2", "default"): GCC's function multiversioning, one clone per target
// chosen when the program starts. The choice is an ifunc whose resolver runs while the dynamic
// loader relocates the program, before a ThreadSanitizer runtime is up; TSan instruments the
// resolver and the program crashes before main. Under TSan only the default clone is built.
#if defined(__SANITIZE_THREAD__)
#define MASA_TARGET_CLONES(...)
#else
#define MASA_TARGET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#endif
