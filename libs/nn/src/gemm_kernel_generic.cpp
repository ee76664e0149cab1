// Baseline kernel: whatever the project's compile flags allow (SSE2 on x86-64).
#define Eigen MasaEigenGeneric
#define MASA_NN_KERNEL_NAME kGeneric
#define MASA_NN_KERNEL_LABEL "generic"
#include "gemm_kernel.inc"
