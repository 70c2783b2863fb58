// AVX-512 twin of window_sum_pool2_plain (window_sum.hpp): 32 columns (two
// vectors) per step, the pair maxima by one permute each.
#include <immintrin.h>

#include "dome/detect/window_sum.hpp"

namespace dome::detect {

namespace {

inline __mmask16 first(int n) {
  return n >= 16 ? static_cast<__mmask16>(0xffff)
                 : static_cast<__mmask16>(n <= 0 ? 0u : (1u << n) - 1u);
}

// (w0 + w1) + w2 over masked columns, as the plain version sums.
inline __m512 sum3(const float* a, const float* b, const float* c, __mmask16 k) {
  return _mm512_add_ps(_mm512_add_ps(_mm512_maskz_loadu_ps(k, a), _mm512_maskz_loadu_ps(k, b)),
                       _mm512_maskz_loadu_ps(k, c));
}

// max(a, b) with the plain version's choice (a > b ? a : b).
inline __m512 max_like_plain(__m512 a, __m512 b) {
  return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(a, b, _CMP_GT_OQ), b, a);
}

}  // namespace

void window_sum_pool2_avx512(const float* w0, const float* w1, const float* w2, long ld, int C,
                             float bias, bool relu, float* dst) {
  const int PC = C / 2;
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  const __m512 vb = _mm512_set1_ps(bias), zero = _mm512_setzero_ps();
  for (int py = 0; py < PC; ++py) {
    const long r0 = 2L * py * ld, r1 = r0 + ld;
    float* out = dst + static_cast<long>(py) * PC;
    for (int x = 0; x < 2 * PC; x += 32) {
      const int n = 2 * PC - x;  // columns left (even)
      const __mmask16 klo = first(n), khi = first(n - 16);
      const __m512 lo = max_like_plain(sum3(w0 + r0 + x, w1 + r0 + x, w2 + r0 + x, klo),
                                       sum3(w0 + r1 + x, w1 + r1 + x, w2 + r1 + x, klo));
      const __m512 hi =
          max_like_plain(sum3(w0 + r0 + x + 16, w1 + r0 + x + 16, w2 + r0 + x + 16, khi),
                         sum3(w0 + r1 + x + 16, w1 + r1 + x + 16, w2 + r1 + x + 16, khi));
      __m512 v = _mm512_add_ps(
          max_like_plain(_mm512_permutex2var_ps(lo, even, hi), _mm512_permutex2var_ps(lo, odd, hi)),
          vb);
      // relu && !(v > 0) ? 0 : v
      if (relu) v = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(v, zero, _CMP_GT_OQ), zero, v);
      _mm512_mask_storeu_ps(out + x / 2, first(n / 2), v);
    }
  }
}

}  // namespace dome::detect
