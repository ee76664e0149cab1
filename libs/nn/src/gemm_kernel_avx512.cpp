// AVX-512 kernel; this file alone is compiled with AVX-512 flags and only runs when the CPU
// reports avx512f/dq/vl/bw (checked in gemm.cpp).
#define Eigen MasaEigenAvx512
#define MASA_NN_KERNEL_NAME kAvx512
#define MASA_NN_KERNEL_LABEL "avx512"
#include "gemm_kernel.inc"
