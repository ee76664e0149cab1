#pragma once
// Allocation-free single-precision GEMM on column-major data: C += A·B.
// Eigen's sequential GEMM takes its packing buffers from the heap when they exceed its stack
// limit; this workspace hands it buffers reserved once, so a product inside process() never
// allocates. It is per stream (not thread-safe), like every other piece of state.
#include <cstdint>
#include <memory>

namespace masa::nn {

class Gemm {
 public:
  Gemm();
  ~Gemm();
  Gemm(Gemm&&) noexcept;
  Gemm& operator=(Gemm&&) noexcept;
  Gemm(const Gemm&) = delete;
  Gemm& operator=(const Gemm&) = delete;

  // Grows the packing buffers so that an (m×k)·(k×n) product needs no allocation. May allocate.
  void reserve(int64_t m, int64_t n, int64_t k);

  // Packs the constant matrix A (a layer's weights) for products with B of 1..max_n columns
  // (max_n ≤ 16: wider products repack at little relative cost), so that run() with this very
  // pointer and shape skips packing it — for a streaming model, one frame at a time, packing the
  // weights was most of the product. Bit-identical to the unpacked run. May allocate. A must not
  // change while packed (prepack again after changing it).
  void prepack(const float* a, int64_t m, int64_t k, int64_t lda, int64_t max_n);
  // Whether run() of this shape with this A uses a prepacked copy.
  bool uses_prepacked(const float* a, int64_t m, int64_t n, int64_t k, int64_t lda) const;

  // C[m×n] += A[m×k] · B[k×n]; column-major with leading dimensions lda, ldb, ldc.
  // Throws std::logic_error when the shape was not reserved (a programming error).
  void run(int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b, int64_t ldb, float* c,
           int64_t ldc) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// y[m] += A[m×k]·x[k], A column-major with leading dimension lda. Allocation-free.
void gemv_accumulate(int64_t m, int64_t k, const float* a, int64_t lda, const float* x, float* y);

// The kernel variant in use ("generic", "avx2+fma" or "avx512"), chosen once from the CPU's
// features; MASA_NN_KERNEL=avx2 or =generic caps it.
const char* kernel_name();

}  // namespace masa::nn
