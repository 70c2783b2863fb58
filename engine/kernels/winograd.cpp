// Winograd F(4x4, 5x5): the matrices, geometry and the weight transform
// (baseline code, run once at load). The matrices come from the points
// 0, 1, -1, 2, -2, 1/2, -1/2, infinity: A^T is their Vandermonde matrix (rows
// p^0..p^3, infinity picks the last row), B^T the inverse transpose of the
// 8-point Vandermonde matrix with every row scaled to coprime integers, and G
// the 5-point Vandermonde matrix with the inverse row scales.
#include "dome/engine/kernels/winograd.hpp"

namespace dome::simd {

const double kWinoAT[kWinoM][kWinoA] = {
    {1, 1, 1, 1, 1, 1, 1, 0},
    {0, 1, -1, 2, -2, 0.5, -0.5, 0},
    {0, 1, 1, 4, 4, 0.25, 0.25, 0},
    {0, 1, -1, 8, -8, 0.125, -0.125, 1},
};

const double kWinoG[kWinoA][kWinoR] = {
    {1.0 / 4, 0, 0, 0, 0},
    {1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18},
    {1.0 / 18, -1.0 / 18, 1.0 / 18, -1.0 / 18, 1.0 / 18},
    {1.0 / 360, 1.0 / 180, 1.0 / 90, 1.0 / 45, 2.0 / 45},
    {1.0 / 360, -1.0 / 180, 1.0 / 90, -1.0 / 45, 2.0 / 45},
    {16.0 / 45, 8.0 / 45, 4.0 / 45, 2.0 / 45, 1.0 / 45},
    {16.0 / 45, -8.0 / 45, 4.0 / 45, -2.0 / 45, 1.0 / 45},
    {0, 0, 0, 0, 1.0 / 4},
};

const double kWinoBT[kWinoA][kWinoA] = {
    {4, 0, -21, 0, 21, 0, -4, 0}, {0, -4, -4, 17, 17, -4, -4, 0}, {0, 4, -4, -17, 17, 4, -4, 0},
    {0, 2, 1, -10, -5, 8, 4, 0},  {0, -2, 1, 10, -5, -8, 4, 0},   {0, 4, 8, -5, -10, 1, 2, 0},
    {0, -4, 8, 5, -10, -1, 2, 0}, {0, -4, 0, 21, 0, -21, 0, 4},
};

WinoGeom wino_geom(int C, int H, int W, int O, int nr, bool pool2, bool relu) {
  WinoGeom g{};
  g.C = C;
  g.H = H;
  g.W = W;
  g.O = O;
  g.OH = H - kWinoR + 1;
  g.OW = W - kWinoR + 1;
  g.TY = (g.OH + kWinoM - 1) / kWinoM;
  g.TX = (g.OW + kWinoM - 1) / kWinoM;
  g.HP = kWinoM * g.TY + kWinoR - 1;
  g.WP = kWinoM * g.TX + kWinoR - 1;
  g.NR = nr;
  g.panels = (O + nr - 1) / nr;
  g.pool2 = pool2;
  g.relu = relu;
  g.out_h = pool2 ? g.OH / 2 : g.OH;
  g.out_w = pool2 ? g.OW / 2 : g.OW;
  return g;
}

namespace {
// The kernel's scratch, in this order (each a multiple of 16 floats so the
// parts stay 64-byte aligned).
size_t round16(size_t n) { return (n + 15) / 16 * 16; }
}  // namespace

size_t wino_scratch_floats(const WinoGeom& g) {
  const size_t op = static_cast<size_t>(g.panels) * g.NR;
  const size_t in = round16(static_cast<size_t>(g.HP) * g.WP * g.C + 16);  // + vector slack
  const size_t u = round16(static_cast<size_t>(kWinoBlockTiles) * kWinoXi * g.C + 16);
  const size_t m = round16(static_cast<size_t>(kWinoBlockTiles) * kWinoXi * op);
  const int side = g.pool2 ? kWinoM / 2 : kWinoM;
  const size_t out = round16(static_cast<size_t>(g.TY) * side * g.TX * side * op);
  return in + u + m + out;
}

void wino_pack(const float* w, const WinoGeom& g, float* out) {
  const int C = g.C, NR = g.NR;
  const size_t total = static_cast<size_t>(kWinoXi) * g.panels * C * NR;
  for (size_t i = 0; i < total; ++i) out[i] = 0.f;
  for (int o = 0; o < g.O; ++o)
    for (int c = 0; c < C; ++c) {
      const float* f = w + (static_cast<size_t>(o) * C + c) * kWinoR * kWinoR;
      double gf[kWinoA][kWinoR];  // G f
      for (int i = 0; i < kWinoA; ++i)
        for (int kx = 0; kx < kWinoR; ++kx) {
          double s = 0;
          for (int ky = 0; ky < kWinoR; ++ky) s += kWinoG[i][ky] * f[ky * kWinoR + kx];
          gf[i][kx] = s;
        }
      for (int i = 0; i < kWinoA; ++i)
        for (int j = 0; j < kWinoA; ++j) {
          double s = 0;  // (G f G^T)[i][j]
          for (int kx = 0; kx < kWinoR; ++kx) s += gf[i][kx] * kWinoG[j][kx];
          const int xi = i * kWinoA + j;
          out[((static_cast<size_t>(xi) * g.panels + o / NR) * C + c) * NR + o % NR] =
              static_cast<float>(s);
        }
    }
}

}  // namespace dome::simd
