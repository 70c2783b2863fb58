// AVX-512 kernel set: 16-float vectors, conv tiles of 4 vectors x Q channels
// (24 of 32 registers at Q = 6), gemm tiles of 6 rows x 64 columns.
#include <immintrin.h>

#include "dome/engine/kernels/simd.hpp"

namespace dome::simd {
namespace avx512_impl {

struct V {
  using T = __m512;
  static constexpr int N = 16;
  static T zero() { return _mm512_setzero_ps(); }
  static T loadu(const float* p) { return _mm512_loadu_ps(p); }
  static T loadu_n(const float* p, int n) { return _mm512_maskz_loadu_ps(mask(n), p); }
  static void storeu(float* p, T v) { _mm512_storeu_ps(p, v); }
  static void storeu_n(float* p, T v, int n) { _mm512_mask_storeu_ps(p, mask(n), v); }
  static T set1(float x) { return _mm512_set1_ps(x); }
  static T fma(T a, T b, T c) { return _mm512_fmadd_ps(a, b, c); }
  static T add(T a, T b) { return _mm512_add_ps(a, b); }
  static T sub(T a, T b) { return _mm512_sub_ps(a, b); }
  static T mul(T a, T b) { return _mm512_mul_ps(a, b); }
  static T max(T a, T b) { return _mm512_max_ps(a, b); }
  // max of adjacent pairs of the 32 floats lo:hi -> 16 floats in order.
  static T pairmax(T lo, T hi) {
    const __m512i even =
        _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i odd =
        _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    return _mm512_max_ps(_mm512_permutex2var_ps(lo, even, hi), _mm512_permutex2var_ps(lo, odd, hi));
  }
  // In-register transpose of the 16 x 16 block r[0..15] (row i = r[i]).
  static void transpose(T* r) {
    T t[16];
    for (int i = 0; i < 16; i += 2) {
      t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
      t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
    }
    // Per group g of 4 rows: u[4g + k] holds, in 128-bit lane L, column 4L + k.
    T u[16];
    for (int g = 0; g < 16; g += 4) {
      u[g] = pd(_mm512_unpacklo_pd(dp(t[g]), dp(t[g + 2])));
      u[g + 1] = pd(_mm512_unpackhi_pd(dp(t[g]), dp(t[g + 2])));
      u[g + 2] = pd(_mm512_unpacklo_pd(dp(t[g + 1]), dp(t[g + 3])));
      u[g + 3] = pd(_mm512_unpackhi_pd(dp(t[g + 1]), dp(t[g + 3])));
    }
    // Row 4L + k = lane L of u[k], u[4 + k], u[8 + k], u[12 + k].
    for (int k = 0; k < 4; ++k) {
      const T v0 = _mm512_shuffle_f32x4(u[k], u[4 + k], 0x44);
      const T v1 = _mm512_shuffle_f32x4(u[k], u[4 + k], 0xEE);
      const T v2 = _mm512_shuffle_f32x4(u[8 + k], u[12 + k], 0x44);
      const T v3 = _mm512_shuffle_f32x4(u[8 + k], u[12 + k], 0xEE);
      r[k] = _mm512_shuffle_f32x4(v0, v2, 0x88);
      r[4 + k] = _mm512_shuffle_f32x4(v0, v2, 0xDD);
      r[8 + k] = _mm512_shuffle_f32x4(v1, v3, 0x88);
      r[12 + k] = _mm512_shuffle_f32x4(v1, v3, 0xDD);
    }
  }
  static __m512d dp(T x) { return _mm512_castps_pd(x); }
  static T pd(__m512d x) { return _mm512_castpd_ps(x); }
  static __mmask16 mask(int n) { return static_cast<__mmask16>((1u << n) - 1u); }
};

constexpr int kConvP = 4;
constexpr int kGemmMR = 6;
constexpr int kGemmNV = 4;

#include "simd_kernels.inc"
#include "winograd_kernels.inc"

}  // namespace avx512_impl

const KernelSet& avx512_kernels() {
  static const KernelSet set = {Isa::Avx512,
                                avx512_impl::N,
                                avx512_impl::kConvP,
                                avx512_impl::kGemmNR,
                                &avx512_impl::conv_flat,
                                &avx512_impl::pool2_bias_act,
                                &avx512_impl::bias_act,
                                &avx512_impl::gemm,
                                &avx512_impl::conv_winograd,
                                &avx512_impl::fma_peak_loop};
  return set;
}

}  // namespace dome::simd
