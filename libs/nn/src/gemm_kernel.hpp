#pragma once
// One GEMM/GEMV kernel per instruction set. Each variant is its own translation unit with Eigen's
// namespace renamed, so the differently compiled template instantiations cannot be merged by the
// linker; gemm.cpp picks one at run time from what the CPU supports.
#include <cstdint>

namespace masa::nn::kernel {

struct Api {
  const char* name;
  // Eigen's cache blocking (kc, mc, nc) for an m×n×k product.
  void (*blocking)(int64_t m, int64_t n, int64_t k, int64_t& mc, int64_t& nc, int64_t& kc);
  // C += A·B (column-major) with packing buffers block_a (kc·mc) and block_b (kc·nc), 64-byte aligned.
  void (*gemm)(int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b, int64_t ldb, float* c,
               int64_t ldc, float* block_a, float* block_b, int64_t mc, int64_t nc, int64_t kc);
  // y[m] += A[m×k]·x[k] (column-major A).
  void (*gemv)(int64_t m, int64_t k, const float* a, int64_t lda, const float* x, float* y);
  // A packed, block by block, as gemm() packs it for blocking (mc, kc): block (i, k) of the
  // blocking's order at packed + i_k_index · mc·kc (rounded up to 16 floats).
  void (*pack_a)(int64_t m, int64_t k, const float* a, int64_t lda, int64_t mc, int64_t kc, float* packed);
  // gemm() with A already packed by pack_a for the same (mc, kc): the same operations in the
  // same order, so the same result to the bit, without packing A again.
  void (*gemm_packed)(int64_t m, int64_t n, int64_t k, const float* packed_a, const float* b, int64_t ldb, float* c,
                      int64_t ldc, float* block_b, int64_t mc, int64_t nc, int64_t kc);
};

// Floats between two packed blocks of A (64-byte aligned).
inline int64_t packed_block_stride(int64_t mc, int64_t kc) { return (mc * kc + 15) / 16 * 16; }

extern const Api kGeneric;
#if defined(MASA_NN_HAVE_AVX2)
extern const Api kAvx2;
#endif
#if defined(MASA_NN_HAVE_AVX512)
extern const Api kAvx512;
#endif

}  // namespace masa::nn::kernel
