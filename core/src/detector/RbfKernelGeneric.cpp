#define RBF_KERNEL_NAMESPACE generic
#include "RbfKernel.inc"
