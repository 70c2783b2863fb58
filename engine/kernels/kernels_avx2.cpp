// AVX2 + FMA kernel set: 8-float vectors, conv tiles of 2 vectors x Q
// channels (15 of 16 registers at Q = 6), gemm tiles of 6 rows x 16 columns.
#include <immintrin.h>

#include "dome/engine/kernels/simd.hpp"

namespace dome::simd {
namespace avx2_impl {

struct V {
  using T = __m256;
  static constexpr int N = 8;
  static T zero() { return _mm256_setzero_ps(); }
  static T loadu(const float* p) { return _mm256_loadu_ps(p); }
  static T loadu_n(const float* p, int n) { return _mm256_maskload_ps(p, mask(n)); }
  static void storeu(float* p, T v) { _mm256_storeu_ps(p, v); }
  static void storeu_n(float* p, T v, int n) { _mm256_maskstore_ps(p, mask(n), v); }
  static T set1(float x) { return _mm256_set1_ps(x); }
  static T fma(T a, T b, T c) { return _mm256_fmadd_ps(a, b, c); }
  static T add(T a, T b) { return _mm256_add_ps(a, b); }
  static T sub(T a, T b) { return _mm256_sub_ps(a, b); }
  static T mul(T a, T b) { return _mm256_mul_ps(a, b); }
  static T max(T a, T b) { return _mm256_max_ps(a, b); }
  // max of adjacent pairs of the 16 floats lo:hi -> 8 floats in order.
  static T pairmax(T lo, T hi) {
    const T m = _mm256_max_ps(_mm256_shuffle_ps(lo, hi, 0x88), _mm256_shuffle_ps(lo, hi, 0xDD));
    // m holds 64-bit chunks (lo01 lo23 hi01 hi23 | lo45 lo67 hi45 hi67): reorder.
    return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(m), 0xD8));
  }
  // In-register transpose of the 8 x 8 block r[0..7] (row i = r[i]).
  static void transpose(T* r) {
    T t[8];
    for (int i = 0; i < 8; i += 2) {
      t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
      t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
    }
    // Per group g of 4 rows: u[4g + k] holds, in 128-bit lane L, column 4L + k.
    T u[8];
    for (int g = 0; g < 8; g += 4) {
      u[g] = pd(_mm256_unpacklo_pd(dp(t[g]), dp(t[g + 2])));
      u[g + 1] = pd(_mm256_unpackhi_pd(dp(t[g]), dp(t[g + 2])));
      u[g + 2] = pd(_mm256_unpacklo_pd(dp(t[g + 1]), dp(t[g + 3])));
      u[g + 3] = pd(_mm256_unpackhi_pd(dp(t[g + 1]), dp(t[g + 3])));
    }
    for (int k = 0; k < 4; ++k) {
      r[k] = _mm256_permute2f128_ps(u[k], u[4 + k], 0x20);
      r[4 + k] = _mm256_permute2f128_ps(u[k], u[4 + k], 0x31);
    }
  }
  static __m256d dp(T x) { return _mm256_castps_pd(x); }
  static T pd(__m256d x) { return _mm256_castpd_ps(x); }
  static __m256i mask(int n) {
    return _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  }
};

constexpr int kConvP = 2;
constexpr int kGemmMR = 6;
constexpr int kGemmNV = 2;

#include "simd_kernels.inc"
#include "winograd_kernels.inc"

}  // namespace avx2_impl

const KernelSet& avx2_kernels() {
  static const KernelSet set = {Isa::Avx2,
                                avx2_impl::N,
                                avx2_impl::kConvP,
                                avx2_impl::kGemmNR,
                                &avx2_impl::conv_flat,
                                &avx2_impl::pool2_bias_act,
                                &avx2_impl::bias_act,
                                &avx2_impl::gemm,
                                &avx2_impl::conv_winograd,
                                &avx2_impl::fma_peak_loop};
  return set;
}

}  // namespace dome::simd
