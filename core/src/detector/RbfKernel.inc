// The portable RBF scoring kernel (baseline x86-64, any CPU); RbfKernelAvx2.cpp is the same
// arithmetic with AVX2+FMA intrinsics, chosen at run time. No Eigen or other shared templates
// here, so code built for different targets cannot be mixed up by the linker.

#include <cstdint>
#include <cstring>

#include "RbfKernel.h"

namespace peduncle::core::detail::RBF_KERNEL_NAMESPACE {

namespace {

/// exp(x) for x in [-708, 0]: Cody-Waite reduction and a degree-12 Taylor polynomial, relative
/// error below 1e-15; branch-free so it vectorises.
inline double expNonPositive(double x) {
  x = x < -708.0 ? -708.0 : x;
  const double shifter = 6755399441055744.0;  // 1.5 * 2^52: rounds to an integer in the mantissa
  const double t = x * 1.4426950408889634 + shifter;
  const double k = t - shifter;
  const double r = (x - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
  double p = 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  uint64_t tb;
  std::memcpy(&tb, &t, 8);
  const uint64_t scaleBits = (tb - 0x4338000000000000ull + 1023u) << 52;
  double scale;
  std::memcpy(&scale, &scaleBits, 8);
  return p * scale;
}

}  // namespace

void rbfAccumulate(const RbfBlock& b) {
  constexpr int kRows = kRbfTileRows;
  constexpr int kCols = kRbfTileCols;
  for (int p0 = 0; p0 < b.rows; p0 += kRows) {
    double sums[kRows] = {};
    for (int j0 = 0; j0 < b.svCount; j0 += kCols) {
      double acc[kRows][kCols] = {};
      for (int k = 0; k < b.dim; ++k) {
        const double* s = b.svT + static_cast<std::size_t>(k) * b.svStride + j0;
#pragma GCC unroll 4
        for (int r = 0; r < kRows; ++r) {
          const double xv = b.x[static_cast<std::size_t>(p0 + r) * b.dim + k];
#pragma GCC unroll 8
          for (int c = 0; c < kCols; ++c) acc[r][c] += xv * s[c];
        }
      }
#pragma GCC unroll 4
      for (int r = 0; r < kRows; ++r) {
        const double xn = b.xNorm[p0 + r];
        double e[kCols];
#pragma GCC unroll 8
        for (int c = 0; c < kCols; ++c) {
          double d2 = xn + b.svNorm[j0 + c] - 2.0 * acc[r][c];
          d2 = d2 < 0.0 ? 0.0 : d2;
          e[c] = expNonPositive(-b.gamma * d2);
        }
        double s = 0.0;
#pragma GCC unroll 8
        for (int c = 0; c < kCols; ++c) s += b.coef[j0 + c] * e[c];
        sums[r] += s;
      }
    }
    for (int r = 0; r < kRows; ++r) b.out[p0 + r] += sums[r];
  }
}

}  // namespace peduncle::core::detail::RBF_KERNEL_NAMESPACE
