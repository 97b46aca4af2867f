// The RBF kernel with AVX2+FMA intrinsics (this file is compiled with -mavx2 -mfma, see
// core/CMakeLists.txt); BatchPredictor calls it only when the CPU has both. Same arithmetic as
// RbfKernel.inc (the portable version): a 4-point x 8-support-vector register tile of dot
// products, then d^2 = |x|^2 + |s|^2 - 2 x.s and a vectorised exp.

#include <immintrin.h>

#include "RbfKernel.h"

namespace peduncle::core::detail::avx2 {

namespace {

/// exp(x) for x in [-708, 0], four at a time: Cody-Waite reduction and a degree-12 Taylor
/// polynomial (relative error below 1e-15), 2^k assembled in the exponent bits.
inline __m256d expNonPositive(__m256d x) {
  const __m256d shifter = _mm256_set1_pd(6755399441055744.0);
  x = _mm256_max_pd(x, _mm256_set1_pd(-708.0));
  const __m256d t = _mm256_fmadd_pd(x, _mm256_set1_pd(1.4426950408889634), shifter);
  const __m256d k = _mm256_sub_pd(t, shifter);
  __m256d r = _mm256_fnmadd_pd(k, _mm256_set1_pd(6.93147180369123816490e-01), x);
  r = _mm256_fnmadd_pd(k, _mm256_set1_pd(1.90821492927058770002e-10), r);
  static const double c[] = {1.0 / 479001600.0,
                             1.0 / 39916800.0,
                             1.0 / 3628800.0,
                             1.0 / 362880.0,
                             1.0 / 40320.0,
                             1.0 / 5040.0,
                             1.0 / 720.0,
                             1.0 / 120.0,
                             1.0 / 24.0,
                             1.0 / 6.0,
                             0.5,
                             1.0,
                             1.0};
  __m256d p = _mm256_set1_pd(c[0]);
  for (int i = 1; i < 13; ++i)
    p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(c[i]));
  const __m256i bits = _mm256_castpd_si256(t);
  const __m256i e = _mm256_slli_epi64(
      _mm256_add_epi64(_mm256_sub_epi64(bits, _mm256_set1_epi64x(0x4338000000000000ll)),
                       _mm256_set1_epi64x(1023)),
      52);
  return _mm256_mul_pd(p, _mm256_castsi256_pd(e));
}

inline double horizontalSum(__m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

}  // namespace

void rbfAccumulate(const RbfBlock& b) {
  static_assert(kRbfTileRows == 4 && kRbfTileCols == 8, "the tile is 4 x (2 x 4 doubles)");
  const __m256d zero = _mm256_setzero_pd();
  const __m256d minusGamma = _mm256_set1_pd(-b.gamma);
  const __m256d two = _mm256_set1_pd(2.0);
  for (int p0 = 0; p0 < b.rows; p0 += 4) {
    const double* x0 = b.x + static_cast<std::size_t>(p0) * b.dim;
    const double* x1 = x0 + b.dim;
    const double* x2 = x1 + b.dim;
    const double* x3 = x2 + b.dim;
    __m256d sum[4] = {zero, zero, zero, zero};
    for (int j0 = 0; j0 < b.svCount; j0 += 8) {
      __m256d a00 = zero, a01 = zero, a10 = zero, a11 = zero;
      __m256d a20 = zero, a21 = zero, a30 = zero, a31 = zero;
      const double* s = b.svT + j0;
      for (int k = 0; k < b.dim; ++k, s += b.svStride) {
        const __m256d s0 = _mm256_loadu_pd(s), s1 = _mm256_loadu_pd(s + 4);
        __m256d v = _mm256_broadcast_sd(x0 + k);
        a00 = _mm256_fmadd_pd(v, s0, a00);
        a01 = _mm256_fmadd_pd(v, s1, a01);
        v = _mm256_broadcast_sd(x1 + k);
        a10 = _mm256_fmadd_pd(v, s0, a10);
        a11 = _mm256_fmadd_pd(v, s1, a11);
        v = _mm256_broadcast_sd(x2 + k);
        a20 = _mm256_fmadd_pd(v, s0, a20);
        a21 = _mm256_fmadd_pd(v, s1, a21);
        v = _mm256_broadcast_sd(x3 + k);
        a30 = _mm256_fmadd_pd(v, s0, a30);
        a31 = _mm256_fmadd_pd(v, s1, a31);
      }
      const __m256d n0 = _mm256_loadu_pd(b.svNorm + j0), n1 = _mm256_loadu_pd(b.svNorm + j0 + 4);
      const __m256d c0 = _mm256_loadu_pd(b.coef + j0), c1 = _mm256_loadu_pd(b.coef + j0 + 4);
      const __m256d acc[4][2] = {{a00, a01}, {a10, a11}, {a20, a21}, {a30, a31}};
      for (int r = 0; r < 4; ++r) {
        const __m256d xn = _mm256_set1_pd(b.xNorm[p0 + r]);
        __m256d d0 = _mm256_fnmadd_pd(two, acc[r][0], _mm256_add_pd(xn, n0));
        __m256d d1 = _mm256_fnmadd_pd(two, acc[r][1], _mm256_add_pd(xn, n1));
        d0 = _mm256_max_pd(d0, zero);
        d1 = _mm256_max_pd(d1, zero);
        sum[r] = _mm256_fmadd_pd(c0, expNonPositive(_mm256_mul_pd(minusGamma, d0)), sum[r]);
        sum[r] = _mm256_fmadd_pd(c1, expNonPositive(_mm256_mul_pd(minusGamma, d1)), sum[r]);
      }
    }
    for (int r = 0; r < 4; ++r)
      b.out[p0 + r] += horizontalSum(sum[r]);
  }
}

}  // namespace peduncle::core::detail::avx2
