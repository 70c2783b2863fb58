// SIMD kernel bodies, written once against a vector traits struct V and
// compiled per ISA (kernels_avx2.cpp, kernels_avx512.cpp), each inside its own
// namespace. Contracts are in simd.hpp. Nothing from the standard library is
// used here: an inline std function instantiated with AVX-512 flags could be
// picked by the linker for baseline code.
//
// Requires, before inclusion: struct V (T, N, zero, loadu, loadu_n, storeu,
// storeu_n, set1, fma, add, max, pairmax), kConvP, kGemmMR, kGemmNV.

using T = typename V::T;
constexpr int N = V::N;
constexpr int kGemmNR = kGemmNV * N;
constexpr int kGemmKC = 256;

// ---- convolution: one register tile of P output vectors x Q channels ------

template <int P, int Q, int K>
inline void conv_tile(const float* in, const ConvGeom& g, const float* wg, float* out) {
  T acc[P][Q];
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 8
    for (int q = 0; q < Q; ++q) acc[p][q] = V::zero();
  const long hw = static_cast<long>(g.H) * g.W;
  for (int c = 0; c < g.C; ++c) {
    const float* ic = in + c * hw;
    const float* wc = wg + static_cast<long>(c) * K * K * Q;
#pragma GCC unroll 8
    for (int ky = 0; ky < K; ++ky) {
#pragma GCC unroll 8
      for (int kx = 0; kx < K; ++kx) {
        const float* src = ic + ky * g.W + kx;
        const float* wk = wc + (ky * K + kx) * Q;
        T x[P];
#pragma GCC unroll 8
        for (int p = 0; p < P; ++p) x[p] = V::loadu(src + p * N);
#pragma GCC unroll 8
        for (int q = 0; q < Q; ++q) {
          const T w = V::set1(wk[q]);
#pragma GCC unroll 8
          for (int p = 0; p < P; ++p) acc[p][q] = V::fma(x[p], w, acc[p][q]);
        }
      }
    }
  }
#pragma GCC unroll 8
  for (int q = 0; q < Q; ++q)
#pragma GCC unroll 8
    for (int p = 0; p < P; ++p) V::storeu(out + static_cast<long>(q) * g.cstride + p * N, acc[p][q]);
}

template <int P, int Q, int K>
inline void conv_tail(int rem, const float* in, const ConvGeom& g, const float* wg, float* out) {
  if constexpr (P > 1) {
    if (rem == P - 1) return conv_tile<P - 1, Q, K>(in, g, wg, out);
    return conv_tail<P - 1, Q, K>(rem, in, g, wg, out);
  }
}

template <int Q, int K>
void conv_flat_qk(const float* in, const ConvGeom& g, const float* packed, float* out) {
  const int full = g.nvec / kConvP;
  const int rem = g.nvec % kConvP;
  for (int grp = 0; grp < g.groups; ++grp) {
    const float* wg = packed + static_cast<long>(grp) * g.C * K * K * Q;
    float* og = out + static_cast<long>(grp) * Q * g.cstride;
    for (int t = 0; t < full; ++t) conv_tile<kConvP, Q, K>(in + t * kConvP * N, g, wg, og + t * kConvP * N);
    if (rem) conv_tail<kConvP, Q, K>(rem, in + full * kConvP * N, g, wg, og + full * kConvP * N);
  }
}

template <int K>
void conv_flat_k(const float* in, const ConvGeom& g, const float* packed, float* out) {
  switch (g.Q) {
    case 4:
      return conv_flat_qk<4, K>(in, g, packed, out);
    case 5:
      return conv_flat_qk<5, K>(in, g, packed, out);
    default:
      return conv_flat_qk<6, K>(in, g, packed, out);
  }
}

void conv_flat(const float* in, const ConvGeom& g, const float* packed, float* out) {
  if (g.K == 3) return conv_flat_k<3>(in, g, packed, out);
  return conv_flat_k<5>(in, g, packed, out);
}

// ---- bias, activation and 2x2 max pooling out of the flat layout ----------

inline T bias_relu(T v, T b, bool relu) {
  v = V::add(v, b);
  return relu ? V::max(v, V::zero()) : v;
}

void pool2_bias_act(const float* flat, int C, int cstride, int W, int OH, int OW, const float* bias,
                    bool relu, float* out) {
  const int PH = OH / 2, PW = OW / 2;
  for (int c = 0; c < C; ++c) {
    const T b = V::set1(bias[c]);
    for (int py = 0; py < PH; ++py) {
      const float* r0 = flat + static_cast<long>(c) * cstride + 2L * py * W;
      const float* r1 = r0 + W;
      float* o = out + (static_cast<long>(c) * PH + py) * PW;
      int px = 0;
      for (; px + N <= PW; px += N) {
        const T lo = V::max(V::loadu(r0 + 2 * px), V::loadu(r1 + 2 * px));
        const T hi = V::max(V::loadu(r0 + 2 * px + N), V::loadu(r1 + 2 * px + N));
        V::storeu(o + px, bias_relu(V::pairmax(lo, hi), b, relu));
      }
      if (px < PW) {
        const int n = PW - px;  // outputs left, < N; inputs 2n
        const int n_lo = 2 * n < N ? 2 * n : N;
        const int n_hi = 2 * n - n_lo;
        const T lo = V::max(V::loadu_n(r0 + 2 * px, n_lo), V::loadu_n(r1 + 2 * px, n_lo));
        const T hi = V::max(V::loadu_n(r0 + 2 * px + N, n_hi), V::loadu_n(r1 + 2 * px + N, n_hi));
        V::storeu_n(o + px, bias_relu(V::pairmax(lo, hi), b, relu), n);
      }
    }
  }
}

void bias_act(const float* flat, int C, int cstride, int W, int OH, int OW, const float* bias,
              bool relu, float* out) {
  for (int c = 0; c < C; ++c) {
    const T b = V::set1(bias[c]);
    for (int y = 0; y < OH; ++y) {
      const float* r = flat + static_cast<long>(c) * cstride + static_cast<long>(y) * W;
      float* o = out + (static_cast<long>(c) * OH + y) * OW;
      int x = 0;
      for (; x + N <= OW; x += N) V::storeu(o + x, bias_relu(V::loadu(r + x), b, relu));
      if (x < OW) V::storeu_n(o + x, bias_relu(V::loadu_n(r + x, OW - x), b, relu), OW - x);
    }
  }
}

// ---- fully connected: MR rows x NR columns register tile ------------------

template <int MR>
inline void gemm_tile(const float* a, long lda, const float* b, int kc, float* c, long ldc,
                      bool first, bool last, const float* bias, bool relu) {
  T acc[MR][kGemmNV];
#pragma GCC unroll 8
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 8
    for (int j = 0; j < kGemmNV; ++j)
      acc[m][j] = first ? V::zero() : V::loadu(c + m * ldc + j * N);
  for (int k = 0; k < kc; ++k) {
    T bv[kGemmNV];
#pragma GCC unroll 8
    for (int j = 0; j < kGemmNV; ++j) bv[j] = V::loadu(b + static_cast<long>(k) * kGemmNR + j * N);
#pragma GCC unroll 8
    for (int m = 0; m < MR; ++m) {
      const T av = V::set1(a[m * lda + k]);
#pragma GCC unroll 8
      for (int j = 0; j < kGemmNV; ++j) acc[m][j] = V::fma(av, bv[j], acc[m][j]);
    }
  }
  if (last) {
#pragma GCC unroll 8
    for (int j = 0; j < kGemmNV; ++j) {
      const T bj = V::loadu(bias + j * N);
#pragma GCC unroll 8
      for (int m = 0; m < MR; ++m) acc[m][j] = bias_relu(acc[m][j], bj, relu);
    }
  }
#pragma GCC unroll 8
  for (int m = 0; m < MR; ++m)
#pragma GCC unroll 8
    for (int j = 0; j < kGemmNV; ++j) V::storeu(c + m * ldc + j * N, acc[m][j]);
}

template <int MR>
inline void gemm_tail(int rem, const float* a, long lda, const float* b, int kc, float* c, long ldc,
                      bool first, bool last, const float* bias, bool relu) {
  if constexpr (MR > 1) {
    if (rem == MR - 1) return gemm_tile<MR - 1>(a, lda, b, kc, c, ldc, first, last, bias, relu);
    return gemm_tail<MR - 1>(rem, a, lda, b, kc, c, ldc, first, last, bias, relu);
  }
}

void gemm(const GemmArgs& g, int panel_begin, int panel_end) {
  for (int panel = panel_begin; panel < panel_end; ++panel) {
    const float* bp = g.packed_b + static_cast<long>(panel) * g.K * kGemmNR;
    const float* bias = g.bias + panel * kGemmNR;
    for (int k0 = 0; k0 < g.K; k0 += kGemmKC) {
      const int kc = g.K - k0 < kGemmKC ? g.K - k0 : kGemmKC;
      const bool first = k0 == 0, last = k0 + kc == g.K;
      int m0 = 0;
      for (; m0 + kGemmMR <= g.M; m0 += kGemmMR)
        gemm_tile<kGemmMR>(g.a + m0 * g.lda + k0, g.lda, bp + static_cast<long>(k0) * kGemmNR, kc,
                           g.c + m0 * g.ldc + panel * kGemmNR, g.ldc, first, last, bias, g.relu);
      if (m0 < g.M)
        gemm_tail<kGemmMR>(g.M - m0, g.a + m0 * g.lda + k0, g.lda, bp + static_cast<long>(k0) * kGemmNR,
                           kc, g.c + m0 * g.ldc + panel * kGemmNR, g.ldc, first, last, bias, g.relu);
    }
  }
}

// ---- peak: 16 independent FMA chains ---------------------------------------

double fma_peak_loop(long iterations) {
  T acc[16];
  const T mul = V::set1(0.999999f), add = V::set1(1e-7f);
#pragma GCC unroll 16
  for (int i = 0; i < 16; ++i) acc[i] = V::set1(static_cast<float>(i));
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) acc[i] = V::fma(acc[i], mul, add);
  }
  T sum = V::zero();
#pragma GCC unroll 16
  for (int i = 0; i < 16; ++i) sum = V::add(sum, acc[i]);
  alignas(64) float out[N];
  V::storeu(out, sum);
  volatile float sink = out[0];  // keeps the loop alive
  (void)sink;
  return 2.0 * 16 * N * static_cast<double>(iterations);
}
