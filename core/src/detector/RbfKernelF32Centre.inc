// Included by the float32 RBF kernels (RbfKernelAvx2F32.cpp, RbfKernelAvx512F32.cpp) inside
// their own namespaces, each compiled with AVX2 and FMA at least: the step both take first.

namespace {

inline double horizontalSum(__m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

/// scratch = float(x - centre) row by row, then the rows' squared norms (from the float values,
/// summed in double).
void centre(const RbfBlockF32& b) {
  const int d = b.dim, d4 = d / 4 * 4;
  float* xNorm = b.scratch + static_cast<std::size_t>(b.rows) * d;
  for (int p = 0; p < b.rows; ++p) {
    const double* x = b.x + static_cast<std::size_t>(p) * d;
    float* out = b.scratch + static_cast<std::size_t>(p) * d;
    __m256d norm = _mm256_setzero_pd();
    int k = 0;
    for (; k < d4; k += 4) {
      const __m128 v =
          _mm256_cvtpd_ps(_mm256_sub_pd(_mm256_loadu_pd(x + k), _mm256_loadu_pd(b.centre + k)));
      _mm_storeu_ps(out + k, v);
      const __m256d w = _mm256_cvtps_pd(v);
      norm = _mm256_fmadd_pd(w, w, norm);
    }
    double tail = 0;
    for (; k < d; ++k) {
      out[k] = static_cast<float>(x[k] - b.centre[k]);
      tail += double(out[k]) * double(out[k]);
    }
    xNorm[p] = static_cast<float>(horizontalSum(norm) + tail);
  }
}

}  // namespace

