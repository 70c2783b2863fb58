// Winograd F(4x4, 5x5) convolution (stride 1, no padding), fp32.
//
// Each 4x4 block of output pixels ("tile") of one output channel is
//   Y = A^T [ sum_c (G g_oc G^T) .* (B^T d_c B) ] A
// with d_c the 8x8 input patch of channel c at the tile's origin (tiles step
// by 4) and g_oc the 5x5 filter: 64 multiplies per tile and channel pair
// instead of 400. The interpolation points are 0, +-1, +-2, +-1/2 and
// infinity (the set of the common F(6x6, 3x3)); the matrices are below, B^T
// with small integers so the input transform is exact up to fp32 rounding of
// sums of up to 8 terms, G (with the 1/f_j fractions) applied once at load in
// double precision.
//
// Kernel (simd.hpp KernelSet::conv_winograd), per image:
//  1. the C x H x W input is transposed to H' x W' x C (c contiguous, zero
//     padded to whole tiles);
//  2. for a block of kBlockTiles tiles: the input transform, vectorised over
//     channels, writes U[xi][tile][c] (xi = 0..63);
//  3. 64 small matrix products M[xi][tile][o] = sum_c U[xi][tile][c] W[xi][c][o]
//     with the gemm register tile of simd_kernels.inc (weights packed per xi
//     as gemm panels [xi][panel][c][NR]);
//  4. the output transform, vectorised over output channels, then the 2x2 max
//     pool (optional), bias and ReLU (optional), into an H x W x O buffer that
//     is finally transposed to the C x H x W output.
// Every output value is computed by the same instructions in the same order
// whatever the batch or thread, as the direct kernel.
//
// Accuracy: the transforms have entries up to 21 (B^T) and 8 (A^T); on the
// network shapes the error against the direct sum is a few 1e-6 of the
// output's magnitude (tests/engine/winograd_test.cpp measures it).
#pragma once

#include <cstddef>

namespace dome::simd {

constexpr int kWinoM = 4;                    // output tile side
constexpr int kWinoR = 5;                    // kernel side
constexpr int kWinoA = kWinoM + kWinoR - 1;  // input tile side (8)
constexpr int kWinoXi = kWinoA * kWinoA;     // 64 transformed positions
constexpr int kWinoBlockTiles = 12;          // tiles per block (2 gemm row tiles)

// The 1-D matrices (correlation form: y = A^T [(G g) .* (B^T d)]).
extern const double kWinoAT[kWinoM][kWinoA];
extern const double kWinoG[kWinoA][kWinoR];
extern const double kWinoBT[kWinoA][kWinoA];

struct WinoGeom {
  int C, H, W;       // input image
  int O;             // output channels
  int OH, OW;        // valid convolution output (H - 4, W - 4)
  int TY, TX;        // tiles: ceil(OH / 4), ceil(OW / 4)
  int HP, WP;        // padded input: 4 * TY + 4, 4 * TX + 4
  int NR;            // gemm panel width of the kernel set
  int panels;        // output channels padded to panels * NR ("OP")
  bool pool2;        // 2x2/2 max pool after the convolution (output OH/2 x OW/2)
  bool relu;         // ReLU (after the bias)
  int out_h, out_w;  // what the kernel writes per channel: OH x OW, or pooled
};

// Geometry for an input C x H x W (H, W >= 5) and O outputs, for a kernel
// set with gemm panel width nr.
WinoGeom wino_geom(int C, int H, int W, int O, int nr, bool pool2, bool relu);
// Floats of per-thread scratch the kernel needs.
size_t wino_scratch_floats(const WinoGeom& g);
// Packs OIHW 5x5 weights: out[xi][panel][c][j] = (G w[o][c] G^T)[xi], o =
// panel * NR + j, zero padded; g.panels * 64 * C * NR floats. Computed in
// double, rounded once.
void wino_pack(const float* w, const WinoGeom& g, float* out);

}  // namespace dome::simd
