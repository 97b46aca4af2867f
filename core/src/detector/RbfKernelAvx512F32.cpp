// The float32 RBF kernel with AVX-512F intrinsics: sixteen lanes a vector, twice the AVX2
// float32 kernel's (RbfKernelAvx2F32.cpp), the same arithmetic otherwise; this file is compiled
// with -mavx512f (core/CMakeLists.txt) and BatchPredictor calls it only when the CPU and the
// operating system support AVX-512F. A 4-point x 32-support-vector register tile of dot products
// (eight accumulators: enough independent chains for two FMA pipes), a 4 x 16 tile for a
// group's last 16, d^2 = |x|^2 + |s|^2 - 2 x.s on centred values, the same float exp, and the
// coefficient-weighted sum in double.

#include <immintrin.h>

#include "RbfKernel.h"

namespace peduncle::core::detail::avx512f32 {

namespace {

/// exp(x) for x in [-87, 0], sixteen at a time: the AVX2 kernel's Cody-Waite reduction and
/// degree-7 polynomial, the power of two applied by scalef (exact, as the AVX2 kernel's
/// exponent bits are).
inline __m512 expNonPositive(__m512 x) {
  const __m512 shifter = _mm512_set1_ps(12582912.0f);  // 1.5 * 2^23
  x = _mm512_max_ps(x, _mm512_set1_ps(-87.0f));
  const __m512 t = _mm512_fmadd_ps(x, _mm512_set1_ps(1.44269504f), shifter);
  const __m512 k = _mm512_sub_ps(t, shifter);
  __m512 r = _mm512_fnmadd_ps(k, _mm512_set1_ps(0.693145752f), x);
  r = _mm512_fnmadd_ps(k, _mm512_set1_ps(1.42860682e-6f), r);
  __m512 p = _mm512_set1_ps(1.0f / 5040.0f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 720.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(p, k);
}

/// sum += coef[0..15] * e, in double.
inline __m512d weighted(__m512 e, const double* coef, __m512d sum) {
  const __m256 lo = _mm512_castps512_ps256(e);
  const __m256 hi = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(e), 1));
  sum = _mm512_fmadd_pd(_mm512_cvtps_pd(lo), _mm512_loadu_pd(coef), sum);
  return _mm512_fmadd_pd(_mm512_cvtps_pd(hi), _mm512_loadu_pd(coef + 8), sum);
}

/// e = exp(-gamma max(0, |x|^2 + |s|^2 - 2 x.s)) of one row's 16 dot products `acc`.
inline __m512 kernelOf(__m512 acc, __m512 xNorm, __m512 svNorm, __m512 minusGamma) {
  const __m512 d = _mm512_fnmadd_ps(_mm512_set1_ps(2.0f), acc, _mm512_add_ps(xNorm, svNorm));
  return expNonPositive(_mm512_mul_ps(minusGamma, _mm512_max_ps(d, _mm512_setzero_ps())));
}

}  // namespace

#include "RbfKernelF32Centre.inc"

void rbfAccumulate(const RbfBlockF32& b) {
  static_assert(kRbfTileRows == 4 && kRbfF32TileCols == 16,
                "groups are padded to 16 support vectors: tiles of 32, then one of 16");
  centre(b);
  const float* xs = b.scratch;
  const float* xNorm = b.scratch + static_cast<std::size_t>(b.rows) * b.dim;
  const __m512 zero = _mm512_setzero_ps();
  const __m512 minusGamma = _mm512_set1_ps(-b.gamma);
  const std::size_t stride = static_cast<std::size_t>(b.svCount);
  for (int p0 = 0; p0 < b.rows; p0 += 4) {
    const float* x0 = xs + static_cast<std::size_t>(p0) * b.dim;
    const float* x1 = x0 + b.dim;
    const float* x2 = x1 + b.dim;
    const float* x3 = x2 + b.dim;
    const __m512 xn[4] = {_mm512_set1_ps(xNorm[p0]), _mm512_set1_ps(xNorm[p0 + 1]),
                          _mm512_set1_ps(xNorm[p0 + 2]), _mm512_set1_ps(xNorm[p0 + 3])};
    __m512d sum[4] = {_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd(),
                      _mm512_setzero_pd()};
    int j0 = 0;
    for (; j0 + 32 <= b.svCount; j0 += 32) {
      __m512 a00 = zero, a01 = zero, a10 = zero, a11 = zero;
      __m512 a20 = zero, a21 = zero, a30 = zero, a31 = zero;
      const float* s = b.svT + j0;
      for (int k = 0; k < b.dim; ++k, s += stride) {
        const __m512 s0 = _mm512_loadu_ps(s), s1 = _mm512_loadu_ps(s + 16);
        __m512 v = _mm512_set1_ps(x0[k]);
        a00 = _mm512_fmadd_ps(v, s0, a00);
        a01 = _mm512_fmadd_ps(v, s1, a01);
        v = _mm512_set1_ps(x1[k]);
        a10 = _mm512_fmadd_ps(v, s0, a10);
        a11 = _mm512_fmadd_ps(v, s1, a11);
        v = _mm512_set1_ps(x2[k]);
        a20 = _mm512_fmadd_ps(v, s0, a20);
        a21 = _mm512_fmadd_ps(v, s1, a21);
        v = _mm512_set1_ps(x3[k]);
        a30 = _mm512_fmadd_ps(v, s0, a30);
        a31 = _mm512_fmadd_ps(v, s1, a31);
      }
      const __m512 n0 = _mm512_loadu_ps(b.svNorm + j0), n1 = _mm512_loadu_ps(b.svNorm + j0 + 16);
      const __m512 acc[4][2] = {{a00, a01}, {a10, a11}, {a20, a21}, {a30, a31}};
      for (int r = 0; r < 4; ++r) {
        sum[r] = weighted(kernelOf(acc[r][0], xn[r], n0, minusGamma), b.coef + j0, sum[r]);
        sum[r] = weighted(kernelOf(acc[r][1], xn[r], n1, minusGamma), b.coef + j0 + 16, sum[r]);
      }
    }
    if (j0 < b.svCount) {  // the group's last 16
      __m512 a0 = zero, a1 = zero, a2 = zero, a3 = zero;
      const float* s = b.svT + j0;
      for (int k = 0; k < b.dim; ++k, s += stride) {
        const __m512 s0 = _mm512_loadu_ps(s);
        a0 = _mm512_fmadd_ps(_mm512_set1_ps(x0[k]), s0, a0);
        a1 = _mm512_fmadd_ps(_mm512_set1_ps(x1[k]), s0, a1);
        a2 = _mm512_fmadd_ps(_mm512_set1_ps(x2[k]), s0, a2);
        a3 = _mm512_fmadd_ps(_mm512_set1_ps(x3[k]), s0, a3);
      }
      const __m512 n0 = _mm512_loadu_ps(b.svNorm + j0);
      const __m512 acc[4] = {a0, a1, a2, a3};
      for (int r = 0; r < 4; ++r)
        sum[r] = weighted(kernelOf(acc[r], xn[r], n0, minusGamma), b.coef + j0, sum[r]);
    }
    for (int r = 0; r < 4; ++r)
      b.out[p0 + r] += _mm512_reduce_add_pd(sum[r]);
  }
}

}  // namespace peduncle::core::detail::avx512f32
