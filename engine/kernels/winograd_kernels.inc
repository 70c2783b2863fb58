// Winograd F(4x4, 5x5) kernel body (winograd.hpp), written against the same
// vector traits V as simd_kernels.inc and included right after it (it uses
// its gemm register tile and bias_relu). Nothing from the standard library.
//
// Requires, in addition to simd_kernels.inc: V::sub, V::mul.

// ---- 1-D transforms on 8 (or 4) vectors ------------------------------------

// u = B^T d. The rows of B^T pair up as (even + odd, even - odd) for the
// points +-p, so 6 of the 8 outputs share their partial sums.
inline void wino_bt8(const T* d, T* u) {
  const T c2 = V::set1(2.f), c4 = V::set1(4.f), c5 = V::set1(5.f), c8 = V::set1(8.f);
  const T c10 = V::set1(10.f), c17 = V::set1(17.f), c21 = V::set1(21.f);
  u[0] = V::fma(c21, V::sub(d[4], d[2]), V::mul(c4, V::sub(d[0], d[6])));
  u[7] = V::fma(c21, V::sub(d[3], d[5]), V::mul(c4, V::sub(d[7], d[1])));
  {  // rows 1, 2: [0 -4 -4 17 17 -4 -4 0], [0 4 -4 -17 17 4 -4 0]
    const T e = V::sub(V::mul(c17, d[4]), V::mul(c4, V::add(d[2], d[6])));
    const T o = V::sub(V::mul(c17, d[3]), V::mul(c4, V::add(d[1], d[5])));
    u[1] = V::add(e, o);
    u[2] = V::sub(e, o);
  }
  {  // rows 3, 4: [0 2 1 -10 -5 8 4 0], [0 -2 1 10 -5 -8 4 0]
    const T e = V::fma(c4, d[6], V::sub(d[2], V::mul(c5, d[4])));
    const T o = V::fma(c8, d[5], V::sub(V::mul(c2, d[1]), V::mul(c10, d[3])));
    u[3] = V::add(e, o);
    u[4] = V::sub(e, o);
  }
  {  // rows 5, 6: [0 4 8 -5 -10 1 2 0], [0 -4 8 5 -10 -1 2 0]
    const T e = V::fma(c2, d[6], V::sub(V::mul(c8, d[2]), V::mul(c10, d[4])));
    const T o = V::add(d[5], V::sub(V::mul(c4, d[1]), V::mul(c5, d[3])));
    u[5] = V::add(e, o);
    u[6] = V::sub(e, o);
  }
}

// y = A^T m (8 -> 4): columns of A^T pair up as (p, -p).
inline void wino_at8(const T* m, T* y) {
  const T s1 = V::add(m[1], m[2]), d1 = V::sub(m[1], m[2]);
  const T s2 = V::add(m[3], m[4]), d2 = V::sub(m[3], m[4]);
  const T s3 = V::add(m[5], m[6]), d3 = V::sub(m[5], m[6]);
  y[0] = V::add(V::add(m[0], s1), V::add(s2, s3));
  y[1] = V::fma(V::set1(0.5f), d3, V::fma(V::set1(2.f), d2, d1));
  y[2] = V::fma(V::set1(0.25f), s3, V::fma(V::set1(4.f), s2, s1));
  y[3] = V::add(V::fma(V::set1(0.125f), d3, V::fma(V::set1(8.f), d2, d1)), m[7]);
}

inline T wino_load(const float* p, int n) { return n == N ? V::loadu(p) : V::loadu_n(p, n); }
inline void wino_store(float* p, T v, int n) {
  if (n == N)
    V::storeu(p, v);
  else
    V::storeu_n(p, v, n);
}

inline long wino_round16(long n) { return (n + 15) / 16 * 16; }

// ---- the convolution of one image -------------------------------------------

void conv_winograd(const float* in, const WinoGeom& g, const float* packed, const float* bias,
                   float* scratch, float* out) {
  const int C = g.C, OP = g.panels * kGemmNR;
  constexpr int A = kWinoA, XI = kWinoXi, BT = kWinoBlockTiles;
  float* hwc = scratch;
  float* ub = hwc + wino_round16(static_cast<long>(g.HP) * g.WP * C + 16);
  float* mb = ub + wino_round16(static_cast<long>(BT) * XI * C + 16);
  float* ob = mb + wino_round16(static_cast<long>(BT) * XI * OP);
  const int side = g.pool2 ? kWinoM / 2 : kWinoM;
  const long ob_w = static_cast<long>(g.TX) * side;  // pixels per row of ob

  // 1. C x H x W -> HP x WP x C, zero padded, by N x N register transposes.
  const long hw = static_cast<long>(g.H) * g.W;
  for (int y = 0; y < g.HP; ++y) {
    float* row = hwc + static_cast<long>(y) * g.WP * C;
    int x0 = 0;
    if (y < g.H) {
      for (; x0 < g.W; x0 += N) {
        const int nx = g.W - x0 < N ? g.W - x0 : N;
        for (int c0 = 0; c0 < C; c0 += N) {
          const int nc = C - c0 < N ? C - c0 : N;
          const float* src = in + c0 * hw + static_cast<long>(y) * g.W + x0;
          T r[N];
#pragma GCC unroll 16
          for (int k = 0; k < N; ++k) r[k] = k < nc ? wino_load(src + k * hw, nx) : V::zero();
          V::transpose(r);
#pragma GCC unroll 16
          for (int k = 0; k < N; ++k)
            if (k < nx) wino_store(row + static_cast<long>(x0 + k) * C + c0, r[k], nc);
        }
      }
      x0 = g.W;
    }
    for (long i = static_cast<long>(x0) * C; i < static_cast<long>(g.WP) * C; ++i) row[i] = 0.f;
  }

  const int ntiles = g.TY * g.TX;
  for (int b0 = 0; b0 < ntiles; b0 += BT) {
    const int nb = ntiles - b0 < BT ? ntiles - b0 : BT;
    // 2. Input transform, vectorised over channels: ub[xi][tb][c].
    for (int tb = 0; tb < nb; ++tb) {
      const int t = b0 + tb, ty = t / g.TX, tx = t % g.TX;
      const float* base = hwc + (static_cast<long>(kWinoM) * ty * g.WP + kWinoM * tx) * C;
      float* u = ub + static_cast<long>(tb) * C;
      for (int cc = 0; cc < C; cc += N) {
        // A partial last chunk overlaps the previous one (full vectors).
        const int c0 = C > N && C - cc < N ? C - N : cc;
        const int n = C - c0 < N ? C - c0 : N;
        T s[A][A];
#pragma GCC unroll 8
        for (int j = 0; j < A; ++j) {
          T d[A], r[A];
#pragma GCC unroll 8
          for (int i = 0; i < A; ++i)
            d[i] = wino_load(base + (static_cast<long>(i) * g.WP + j) * C + c0, n);
          wino_bt8(d, r);
#pragma GCC unroll 8
          for (int i = 0; i < A; ++i) s[i][j] = r[i];
        }
#pragma GCC unroll 8
        for (int i = 0; i < A; ++i) {
          T r[A];
          wino_bt8(s[i], r);
#pragma GCC unroll 8
          for (int j = 0; j < A; ++j) wino_store(u + static_cast<long>(i * A + j) * BT * C + c0, r[j], n);
        }
      }
    }
    // 3. 64 products [nb x C] x [C x OP] with the gemm register tile.
    const long lda = C, ldc = OP;
    for (int xi = 0; xi < XI; ++xi)
      for (int panel = 0; panel < g.panels; ++panel) {
        const float* bp = packed + (static_cast<long>(xi) * g.panels + panel) * C * kGemmNR;
        const float* a = ub + static_cast<long>(xi) * BT * C;
        float* c = mb + static_cast<long>(xi) * BT * OP + panel * kGemmNR;
        int m0 = 0;
        for (; m0 + kGemmMR <= nb; m0 += kGemmMR)
          gemm_tile<kGemmMR>(a + m0 * lda, lda, bp, C, c + m0 * ldc, ldc, true, false, nullptr,
                             false);
        if (m0 < nb)
          gemm_tail<kGemmMR>(nb - m0, a + m0 * lda, lda, bp, C, c + m0 * ldc, ldc, true, false,
                             nullptr, false);
      }
    // 4. Output transform, vectorised over output channels, then pool, bias
    // and ReLU into ob[y][x][o].
    for (int tb = 0; tb < nb; ++tb) {
      const int t = b0 + tb, ty = t / g.TX, tx = t % g.TX;
      const float* m = mb + static_cast<long>(tb) * OP;
      for (int oo = 0; oo < g.O; oo += N) {
        const int o0 = g.O > N && g.O - oo < N ? g.O - N : oo;  // as the input
        const int n = g.O - o0 < N ? g.O - o0 : N;
        T s[A][kWinoM];
#pragma GCC unroll 8
        for (int i = 0; i < A; ++i) {
          T row[A];
#pragma GCC unroll 8
          for (int j = 0; j < A; ++j) row[j] = V::loadu(m + static_cast<long>(i * A + j) * BT * OP + o0);
          wino_at8(row, s[i]);
        }
        T y[kWinoM][kWinoM];
#pragma GCC unroll 4
        for (int x = 0; x < kWinoM; ++x) {
          T col[A], r[kWinoM];
#pragma GCC unroll 8
          for (int i = 0; i < A; ++i) col[i] = s[i][x];
          wino_at8(col, r);
#pragma GCC unroll 4
          for (int k = 0; k < kWinoM; ++k) y[k][x] = r[k];
        }
        const T b = wino_load(bias + o0, n);
        if (g.pool2) {
#pragma GCC unroll 2
          for (int py = 0; py < 2; ++py)
#pragma GCC unroll 2
            for (int px = 0; px < 2; ++px) {
              const T v = V::max(V::max(y[2 * py][2 * px], y[2 * py][2 * px + 1]),
                                 V::max(y[2 * py + 1][2 * px], y[2 * py + 1][2 * px + 1]));
              const long pix = (2L * ty + py) * ob_w + 2L * tx + px;
              V::storeu(ob + pix * OP + o0, bias_relu(v, b, g.relu));
            }
        } else {
#pragma GCC unroll 4
          for (int k = 0; k < kWinoM; ++k)
#pragma GCC unroll 4
            for (int x = 0; x < kWinoM; ++x) {
              const long pix = (4L * ty + k) * ob_w + 4L * tx + x;
              V::storeu(ob + pix * OP + o0, bias_relu(y[k][x], b, g.relu));
            }
        }
      }
    }
  }

  // 5. ob[y][x][o] -> out[o][y][x] (valid region only), by N x N register
  // transposes (ob rows hold OP >= O floats, so full loads stay inside).
  const long plane = static_cast<long>(g.out_h) * g.out_w;
  for (int y = 0; y < g.out_h; ++y)
    for (int x0 = 0; x0 < g.out_w; x0 += N) {
      const int nx = g.out_w - x0 < N ? g.out_w - x0 : N;
      for (int o0 = 0; o0 < g.O; o0 += N) {
        const int no = g.O - o0 < N ? g.O - o0 : N;
        const float* src = ob + (static_cast<long>(y) * ob_w + x0) * OP + o0;
        T r[N];
#pragma GCC unroll 16
        for (int k = 0; k < N; ++k) r[k] = k < nx ? V::loadu(src + k * OP) : V::zero();
        V::transpose(r);
        float* dst = out + o0 * plane + static_cast<long>(y) * g.out_w + x0;
#pragma GCC unroll 16
        for (int k = 0; k < N; ++k)
          if (k < no) wino_store(dst + k * plane, r[k], nx);
      }
    }
}
