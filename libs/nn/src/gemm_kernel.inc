// Body shared by the kernel variants; the including file defines MASA_NN_KERNEL_NAME and
// renames Eigen's namespace before including this.
#include <Eigen/Core>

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

void gemv(int64_t m, int64_t k, const float* a, int64_t lda, const float* x, float* y) {
  using Mat = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  Mat A(a, m, k, Eigen::OuterStride<>(lda));
  Eigen::Map<const Eigen::VectorXf> X(x, k);
  Eigen::Map<Eigen::VectorXf> Y(y, m);
  Y.noalias() += A * X;
}
}  // namespace

namespace masa::nn::kernel {
const Api MASA_NN_KERNEL_NAME{MASA_NN_KERNEL_LABEL, blocking, gemm, gemv};
}
