#include "masa/nn/gemm.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "gemm_kernel.hpp"

namespace masa::nn {

namespace {
const kernel::Api& select_kernel() {
  // MASA_NN_KERNEL=generic|avx2 caps the variant (for comparisons and for CPUs that throttle).
  const char* force = std::getenv("MASA_NN_KERNEL");
  const std::string_view cap = force ? force : "";
  (void)cap;
#if defined(MASA_NN_HAVE_AVX512)
  if (cap.empty() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw")) {
    return kernel::kAvx512;
  }
#endif
#if defined(MASA_NN_HAVE_AVX2)
  if (cap != "generic" && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return kernel::kAvx2;
#endif
  return kernel::kGeneric;
}
const kernel::Api& active() {
  static const kernel::Api& k = select_kernel();
  return k;
}

struct AlignedFree {
  void operator()(float* p) const { std::free(p); }
};
}  // namespace

const char* kernel_name() { return active().name; }

struct Gemm::Impl {
  std::unique_ptr<float, AlignedFree> a, b;
  size_t size_a = 0, size_b = 0;
  struct Packed {
    const float* a;
    int64_t m, k, lda, mc, kc;
    std::unique_ptr<float, AlignedFree> data;
    size_t size = 0;
  };
  std::vector<Packed> packed;
  const Packed* find(const float* a, int64_t m, int64_t k, int64_t lda, int64_t mc, int64_t kc) const {
    for (const auto& p : packed)
      if (p.a == a && p.m == m && p.k == k && p.lda == lda && p.mc == mc && p.kc == kc) return &p;
    return nullptr;
  }
  static void grow(std::unique_ptr<float, AlignedFree>& p, size_t& have, size_t need) {
    if (need <= have) return;
    const size_t bytes = ((need * sizeof(float) + 63) / 64) * 64;
    p.reset(static_cast<float*>(std::aligned_alloc(64, bytes)));
    if (!p) throw std::bad_alloc();
    have = need;
  }
};

Gemm::Gemm() : impl_(std::make_unique<Impl>()) {}
Gemm::~Gemm() = default;
Gemm::Gemm(Gemm&&) noexcept = default;
Gemm& Gemm::operator=(Gemm&&) noexcept = default;

void Gemm::reserve(int64_t m, int64_t n, int64_t k) {
  // Callers may run any n up to the maximum (a shorter last block, a streaming hop) and the
  // blocking heuristic is not monotonic in n, so take the largest buffers over every n ≤ the
  // maximum (halving only covered powers-of-two fractions: a 2600-frame block of a model
  // reserved for 8192 failed). m is a layer's fixed width; halving it covers the kernels' m.
  for (int64_t mm = m; mm >= 1; mm /= 2) {
    for (int64_t nn = n; nn >= 1; --nn) {
      int64_t mc, nc, kc;
      active().blocking(mm, nn, k, mc, nc, kc);
      Impl::grow(impl_->a, impl_->size_a, static_cast<size_t>(kc * mc));
      Impl::grow(impl_->b, impl_->size_b, static_cast<size_t>(kc * nc));
    }
  }
}

void Gemm::prepack(const float* a, int64_t m, int64_t k, int64_t lda, int64_t max_n) {
  if (m <= 0 || k <= 0) return;
  std::erase_if(impl_->packed, [&](const Impl::Packed& p) { return p.a == a; });
  for (int64_t n = 1; n <= std::min<int64_t>(max_n, 16); ++n) {
    int64_t mc, nc, kc;
    active().blocking(m, n, k, mc, nc, kc);
    mc = std::min(mc, m);
    if (impl_->find(a, m, k, lda, mc, kc) != nullptr) continue;
    Impl::Packed p{a, m, k, lda, mc, kc, nullptr, 0};
    const int64_t blocks = ((m + mc - 1) / mc) * ((k + kc - 1) / kc);
    Impl::grow(p.data, p.size, static_cast<size_t>(blocks * kernel::packed_block_stride(mc, kc)));
    active().pack_a(m, k, a, lda, mc, kc, p.data.get());
    impl_->packed.push_back(std::move(p));
  }
}

bool Gemm::uses_prepacked(const float* a, int64_t m, int64_t n, int64_t k, int64_t lda) const {
  int64_t mc, nc, kc;
  active().blocking(m, n, k, mc, nc, kc);
  return impl_->find(a, m, k, lda, std::min(mc, m), kc) != nullptr;
}

void Gemm::run(int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b, int64_t ldb, float* c,
               int64_t ldc) const {
  if (m <= 0 || n <= 0 || k <= 0) return;
  int64_t mc, nc, kc;
  active().blocking(m, n, k, mc, nc, kc);
  if (static_cast<size_t>(kc * std::min(mc, m)) > impl_->size_a ||
      static_cast<size_t>(kc * std::min(nc, n)) > impl_->size_b) {
    throw std::logic_error("nn::Gemm: product shape was not reserved");
  }
  if (const auto* p = impl_->find(a, m, k, lda, std::min(mc, m), kc); p != nullptr) {
    active().gemm_packed(m, n, k, p->data.get(), b, ldb, c, ldc, impl_->b.get(), mc, nc, kc);
    return;
  }
  active().gemm(m, n, k, a, lda, b, ldb, c, ldc, impl_->a.get(), impl_->b.get(), mc, nc, kc);
}

void gemv_accumulate(int64_t m, int64_t k, const float* a, int64_t lda, const float* x, float* y) {
  active().gemv(m, k, a, lda, x, y);
}

}  // namespace masa::nn
