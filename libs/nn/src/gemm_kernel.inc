// Body shared by the kernel variants; the including file defines MASA_NN_KERNEL_NAME and
// renames Eigen's namespace before including this.
#include <Eigen/Core>

#include <algorithm>

#include "gemm_kernel.hpp"

namespace {
using Blocking = Eigen::internal::level3_blocking<float, float>;

struct FixedBlocking : Blocking {
  FixedBlocking(float* a, float* b, Eigen::Index mc, Eigen::Index nc, Eigen::Index kc) {
    this->m_blockA = a;
    this->m_blockB = b;
    this->m_mc = mc;
    this->m_nc = nc;
    this->m_kc = kc;
  }
};

void blocking(int64_t m, int64_t n, int64_t k, int64_t& mc, int64_t& nc, int64_t& kc) {
  Eigen::Index kk = k, mm = m, nn = n;
  Eigen::internal::computeProductBlockingSizes<float, float, 1, Eigen::Index>(kk, mm, nn, 1);
  mc = mm;
  nc = nn;
  kc = kk;
}

void gemm(int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b, int64_t ldb, float* c,
          int64_t ldc, float* block_a, float* block_b, int64_t mc, int64_t nc, int64_t kc) {
  FixedBlocking bl(block_a, block_b, mc, nc, kc);
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, float, Eigen::ColMajor, false, float, Eigen::ColMajor,
                                                 false, Eigen::ColMajor, 1>::run(m, n, k, a, lda, b, ldb, c, 1, ldc,
                                                                                 1.0f, bl, nullptr);
}

using Index = Eigen::Index;
using Traits = Eigen::internal::gebp_traits<float, float>;
using LhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;
using RhsMapper = Eigen::internal::const_blas_data_mapper<float, Index, Eigen::ColMajor>;
using ResMapper = Eigen::internal::blas_data_mapper<float, Index, Eigen::ColMajor, Eigen::Unaligned, 1>;

// The loops of Eigen's sequential general_matrix_matrix_product::run (Eigen 3.4,
// GeneralMatrixMatrix.h), with the packing of A taken out: read for the order, not copied.
void pack_a(int64_t m, int64_t k, const float* a, int64_t lda, int64_t mc, int64_t kc, float* packed) {
  Eigen::internal::gemm_pack_lhs<float, Index, LhsMapper, Traits::mr, Traits::LhsProgress, Traits::LhsPacket4Packing,
                                 Eigen::ColMajor>
      pack;
  const LhsMapper lhs(a, lda);
  mc = std::min(m, mc);
  const int64_t stride = masa::nn::kernel::packed_block_stride(mc, kc);
  int64_t block = 0;
  for (int64_t i2 = 0; i2 < m; i2 += mc)
    for (int64_t k2 = 0; k2 < k; k2 += kc, ++block)
      pack(packed + block * stride, lhs.getSubMapper(i2, k2), std::min(k2 + kc, k) - k2, std::min(i2 + mc, m) - i2);
}

void gemm_packed(int64_t m, int64_t n, int64_t k, const float* packed_a, const float* b, int64_t ldb, float* c,
                 int64_t ldc, float* block_b, int64_t mc, int64_t nc, int64_t kc) {
  Eigen::internal::gemm_pack_rhs<float, Index, RhsMapper, Traits::nr, Eigen::ColMajor> pack_rhs;
  Eigen::internal::gebp_kernel<float, float, Index, ResMapper, Traits::mr, Traits::nr, false, false> gebp;
  const RhsMapper rhs(b, ldb);
  const ResMapper res(c, ldc, 1);
  mc = std::min(m, mc);
  nc = std::min(n, nc);
  const int64_t stride = masa::nn::kernel::packed_block_stride(mc, kc);
  const bool pack_rhs_once = mc != m && kc == k && nc == n;
  int64_t block = 0;
  for (int64_t i2 = 0; i2 < m; i2 += mc) {
    const int64_t actual_mc = std::min(i2 + mc, m) - i2;
    for (int64_t k2 = 0; k2 < k; k2 += kc, ++block) {
      const int64_t actual_kc = std::min(k2 + kc, k) - k2;
      const float* block_a = packed_a + block * stride;
      for (int64_t j2 = 0; j2 < n; j2 += nc) {
        const int64_t actual_nc = std::min(j2 + nc, n) - j2;
        if (!pack_rhs_once || i2 == 0) pack_rhs(block_b, rhs.getSubMapper(k2, j2), actual_kc, actual_nc);
        gebp(res.getSubMapper(i2, j2), block_a, block_b, actual_mc, actual_kc, actual_nc, 1.0f);
      }
    }
  }
}

void gemv(int64_t m, int64_t k, const float* a, int64_t lda, const float* x, float* y) {
  using Mat = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  Mat A(a, m, k, Eigen::OuterStride<>(lda));
  Eigen::Map<const Eigen::VectorXf> X(x, k);
  Eigen::Map<Eigen::VectorXf> Y(y, m);
  Y.noalias() += A * X;
}
}  // namespace

namespace masa::nn::kernel {
const Api MASA_NN_KERNEL_NAME{MASA_NN_KERNEL_LABEL, blocking, gemm, gemv, pack_a, gemm_packed};
}
