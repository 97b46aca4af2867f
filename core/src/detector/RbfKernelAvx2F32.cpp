// The float32 RBF kernel with AVX2+FMA intrinsics: eight lanes a vector, twice the double
// kernel's (RbfKernelAvx2.cpp); this file is compiled with -mavx2 -mfma (core/CMakeLists.txt)
// and BatchPredictor calls it only when the CPU has both. A 4-point x 16-support-vector register
// tile of dot products, d^2 = |x|^2 + |s|^2 - 2 x.s on centred values, a float exp, and the
// coefficient-weighted sum in double.

#include <immintrin.h>

#include "RbfKernel.h"

namespace peduncle::core::detail::avx2f32 {

namespace {

/// exp(x) for x in [-87, 0], eight at a time: Cody-Waite reduction with a two-part ln 2 and a
/// degree-7 Taylor polynomial on |r| <= ln 2 / 2 (truncation below 6e-9, under float's
/// rounding), 2^k assembled in the exponent bits.
inline __m256 expNonPositive(__m256 x) {
  const __m256 shifter = _mm256_set1_ps(12582912.0f);  // 1.5 * 2^23
  x = _mm256_max_ps(x, _mm256_set1_ps(-87.0f));
  const __m256 t = _mm256_fmadd_ps(x, _mm256_set1_ps(1.44269504f), shifter);
  const __m256 k = _mm256_sub_ps(t, shifter);
  __m256 r = _mm256_fnmadd_ps(k, _mm256_set1_ps(0.693145752f), x);
  r = _mm256_fnmadd_ps(k, _mm256_set1_ps(1.42860682e-6f), r);
  __m256 p = _mm256_set1_ps(1.0f / 5040.0f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 720.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 120.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 24.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f / 6.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(0.5f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.0f));
  const __m256i bits = _mm256_castps_si256(t);
  const __m256i e =
      _mm256_slli_epi32(_mm256_add_epi32(_mm256_sub_epi32(bits, _mm256_set1_epi32(0x4B400000)),
                                         _mm256_set1_epi32(127)),
                        23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}

/// sum += coef[0..7] * e, in double.
inline __m256d weighted(__m256 e, const double* coef, __m256d sum) {
  sum = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(e)), _mm256_loadu_pd(coef), sum);
  return _mm256_fmadd_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(e, 1)), _mm256_loadu_pd(coef + 4),
                         sum);
}

}  // namespace

#include "RbfKernelF32Centre.inc"

void rbfAccumulate(const RbfBlockF32& b) {
  static_assert(kRbfTileRows == 4 && kRbfF32TileCols == 16, "the tile is 4 x (2 x 8 floats)");
  centre(b);
  const float* xs = b.scratch;
  const float* xNorm = b.scratch + static_cast<std::size_t>(b.rows) * b.dim;
  const __m256 zero = _mm256_setzero_ps();
  const __m256 minusGamma = _mm256_set1_ps(-b.gamma);
  const __m256 two = _mm256_set1_ps(2.0f);
  const std::size_t stride = static_cast<std::size_t>(b.svCount);
  for (int p0 = 0; p0 < b.rows; p0 += 4) {
    const float* x0 = xs + static_cast<std::size_t>(p0) * b.dim;
    const float* x1 = x0 + b.dim;
    const float* x2 = x1 + b.dim;
    const float* x3 = x2 + b.dim;
    __m256d sum[4] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(),
                      _mm256_setzero_pd()};
    for (int j0 = 0; j0 < b.svCount; j0 += 16) {
      __m256 a00 = zero, a01 = zero, a10 = zero, a11 = zero;
      __m256 a20 = zero, a21 = zero, a30 = zero, a31 = zero;
      const float* s = b.svT + j0;
      for (int k = 0; k < b.dim; ++k, s += stride) {
        const __m256 s0 = _mm256_loadu_ps(s), s1 = _mm256_loadu_ps(s + 8);
        __m256 v = _mm256_broadcast_ss(x0 + k);
        a00 = _mm256_fmadd_ps(v, s0, a00);
        a01 = _mm256_fmadd_ps(v, s1, a01);
        v = _mm256_broadcast_ss(x1 + k);
        a10 = _mm256_fmadd_ps(v, s0, a10);
        a11 = _mm256_fmadd_ps(v, s1, a11);
        v = _mm256_broadcast_ss(x2 + k);
        a20 = _mm256_fmadd_ps(v, s0, a20);
        a21 = _mm256_fmadd_ps(v, s1, a21);
        v = _mm256_broadcast_ss(x3 + k);
        a30 = _mm256_fmadd_ps(v, s0, a30);
        a31 = _mm256_fmadd_ps(v, s1, a31);
      }
      const __m256 n0 = _mm256_loadu_ps(b.svNorm + j0), n1 = _mm256_loadu_ps(b.svNorm + j0 + 8);
      const __m256 acc[4][2] = {{a00, a01}, {a10, a11}, {a20, a21}, {a30, a31}};
      for (int r = 0; r < 4; ++r) {
        const __m256 xn = _mm256_set1_ps(xNorm[p0 + r]);
        __m256 d0 = _mm256_fnmadd_ps(two, acc[r][0], _mm256_add_ps(xn, n0));
        __m256 d1 = _mm256_fnmadd_ps(two, acc[r][1], _mm256_add_ps(xn, n1));
        d0 = _mm256_max_ps(d0, zero);
        d1 = _mm256_max_ps(d1, zero);
        sum[r] = weighted(expNonPositive(_mm256_mul_ps(minusGamma, d0)), b.coef + j0, sum[r]);
        sum[r] = weighted(expNonPositive(_mm256_mul_ps(minusGamma, d1)), b.coef + j0 + 8, sum[r]);
      }
    }
    for (int r = 0; r < 4; ++r)
      b.out[p0 + r] += horizontalSum(sum[r]);
  }
}

}  // namespace peduncle::core::detail::avx2f32
