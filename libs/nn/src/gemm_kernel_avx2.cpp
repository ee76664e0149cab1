// AVX2 + FMA kernel; this file alone is compiled with -mavx2 -mfma and only runs when the CPU
// reports both (checked in gemm.cpp).
#define Eigen MasaEigenAvx2
#define MASA_NN_KERNEL_NAME kAvx2
#define MASA_NN_KERNEL_LABEL "avx2+fma"
#include "gemm_kernel.inc"
