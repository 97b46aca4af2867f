// Compiled with -mavx2 -mfma (see core/CMakeLists.txt); called only when the CPU has both.
#define RBF_KERNEL_NAMESPACE avx2
#include "RbfKernel.inc"
