// AVX-512 BF16 convolution (bf16.hpp). This file gets the AVX-512 flags from
// its name; the BF16 instructions are enabled for it alone and only run after
// bf16_supported() said yes.
#include <immintrin.h>

#include "dome/engine/kernels/bf16.hpp"

#pragma GCC target("avx512bf16")

namespace dome::simd {

namespace {

constexpr int N = 16;
constexpr int kP = 4;  // output vectors per register tile (as the fp32 kernel)

// Rounded bf16 bit patterns of 16 floats, in the low 16 bits of each lane.
inline __m512i round_bf16(__m512 x) {
  const __m512i u = _mm512_castps_si512(x);
  const __m512i lsb = _mm512_and_si512(_mm512_srli_epi32(u, 16), _mm512_set1_epi32(1));
  const __m512i r = _mm512_add_epi32(u, _mm512_add_epi32(_mm512_set1_epi32(0x7fff), lsb));
  // NaN: keep it a (quiet) NaN instead of rounding into infinity.
  const __mmask16 nan = _mm512_cmp_ps_mask(x, x, _CMP_UNORD_Q);
  const __m512i q = _mm512_or_si512(u, _mm512_set1_epi32(0x400000));
  return _mm512_srli_epi32(_mm512_mask_mov_epi32(r, nan, q), 16);
}

// bf16_bits (bf16.cpp) again: an out-of-line call from here is fine, but a
// shared inline function compiled with these flags could be picked by the
// linker for baseline code.
uint32_t bits_of(float x) {
  uint32_t u;
  __builtin_memcpy(&u, &x, 4);
  if ((u & 0x7f800000u) == 0x7f800000u && (u & 0x7fffffu)) return (u >> 16) | 0x40u;
  return (u + 0x7fffu + ((u >> 16) & 1u)) >> 16;
}

template <int P, int Q, int K>
inline void tile(const uint32_t* in, const ConvGeom& g, const uint32_t* wg, float* out) {
  __m512 acc[P][Q];
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 8
    for (int q = 0; q < Q; ++q) acc[p][q] = _mm512_setzero_ps();
  const long hw = static_cast<long>(g.H) * g.W;
  const int pairs = (g.C + 1) / 2;
  for (int cp = 0; cp < pairs; ++cp) {
    const uint32_t* ic = in + cp * hw;
    const uint32_t* wc = wg + static_cast<long>(cp) * K * K * Q;
#pragma GCC unroll 8
    for (int ky = 0; ky < K; ++ky) {
#pragma GCC unroll 8
      for (int kx = 0; kx < K; ++kx) {
        const uint32_t* src = ic + ky * g.W + kx;
        const uint32_t* wk = wc + (ky * K + kx) * Q;
        __m512bh x[P];
#pragma GCC unroll 8
        for (int p = 0; p < P; ++p) x[p] = (__m512bh)_mm512_loadu_si512(src + p * N);
#pragma GCC unroll 8
        for (int q = 0; q < Q; ++q) {
          const __m512bh w = (__m512bh)_mm512_set1_epi32(static_cast<int>(wk[q]));
#pragma GCC unroll 8
          for (int p = 0; p < P; ++p) acc[p][q] = _mm512_dpbf16_ps(acc[p][q], x[p], w);
        }
      }
    }
  }
#pragma GCC unroll 8
  for (int q = 0; q < Q; ++q)
#pragma GCC unroll 8
    for (int p = 0; p < P; ++p)
      _mm512_storeu_ps(out + static_cast<long>(q) * g.cstride + p * N, acc[p][q]);
}

template <int P, int Q, int K>
inline void tail(int rem, const uint32_t* in, const ConvGeom& g, const uint32_t* wg, float* out) {
  if constexpr (P > 1) {
    if (rem == P - 1) return tile<P - 1, Q, K>(in, g, wg, out);
    return tail<P - 1, Q, K>(rem, in, g, wg, out);
  }
}

template <int Q, int K>
void conv_qk(const uint32_t* in, const ConvGeom& g, const uint32_t* packed, float* out) {
  const int full = g.nvec / kP, rem = g.nvec % kP, pairs = (g.C + 1) / 2;
  for (int grp = 0; grp < g.groups; ++grp) {
    const uint32_t* wg = packed + static_cast<long>(grp) * pairs * K * K * Q;
    float* og = out + static_cast<long>(grp) * Q * g.cstride;
    for (int t = 0; t < full; ++t) tile<kP, Q, K>(in + t * kP * N, g, wg, og + t * kP * N);
    if (rem) tail<kP, Q, K>(rem, in + full * kP * N, g, wg, og + full * kP * N);
  }
}

template <int K>
void conv_k(const uint32_t* in, const ConvGeom& g, const uint32_t* packed, float* out) {
  switch (g.Q) {
    case 4:
      return conv_qk<4, K>(in, g, packed, out);
    case 5:
      return conv_qk<5, K>(in, g, packed, out);
    default:
      return conv_qk<6, K>(in, g, packed, out);
  }
}

}  // namespace

void to_bf16_pairs(const float* in, int C, long hw, uint32_t* out) {
  for (int c = 0; c < C; c += 2) {
    const float* a = in + c * hw;
    const float* b = c + 1 < C ? a + hw : nullptr;
    uint32_t* o = out + (c / 2) * hw;
    long i = 0;
    for (; i + N <= hw; i += N) {
      const __m512i lo = round_bf16(_mm512_loadu_ps(a + i));
      const __m512i hi =
          b ? _mm512_slli_epi32(round_bf16(_mm512_loadu_ps(b + i)), 16) : _mm512_setzero_si512();
      _mm512_storeu_si512(o + i, _mm512_or_si512(lo, hi));
    }
    for (; i < hw; ++i) o[i] = bits_of(a[i]) | (b ? bits_of(b[i]) << 16 : 0u);
  }
}

void conv_flat_bf16(const uint32_t* pairs, const ConvGeom& g, const uint32_t* packed, float* out) {
  if (g.K == 3) return conv_k<3>(pairs, g, packed, out);
  return conv_k<5>(pairs, g, packed, out);
}

}  // namespace dome::simd
