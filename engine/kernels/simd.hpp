// The SIMD kernel sets (AVX2+FMA, AVX-512). One template source,
// simd_kernels.inc, is compiled once per ISA with that ISA's flags; the
// network picks a set once, from engine/isa.hpp. Each kernel has a reference
// twin in reference.hpp and is tested against it (tests/engine/).
//
// Contracts:
//  * conv_flat computes a stride-1, unpadded KxK convolution of one C x H x W
//    image "flat": output pixel p = y * W + x for p < nvec * lanes, i.e. rows
//    keep the input's width W and columns x >= OW are garbage. This turns the
//    output into one contiguous run of vectors with no edge cases. It reads
//    up to lanes - 1 floats past the image (Tensor keeps that slack zeroed).
//    Weights are packed [group][c][ky*K+kx][q], q < Q, output channels padded
//    with zeros to groups * Q. No bias: it is added after pooling (exact,
//    because max commutes with adding a constant and with ReLU).
//  * pool2_bias_act / bias_act read that flat layout and write a compact
//    C x OH' x OW' image, adding the bias and (optionally) applying ReLU.
//  * gemm computes C[m][n] = act(bias[n] + sum_k A[m][k] B[k][n]) for panels
//    [panel_begin, panel_end) of NR output columns. B is packed
//    [panel][k][NR] (zero padded), C has row stride ldc >= panels * NR. Every
//    output is one FMA chain over k = 0..K-1 in order, whatever M, the tile
//    it falls in or the thread that runs it: results are bit-identical for
//    every batch split and thread count.
#pragma once

#include "dome/engine/isa.hpp"
#include "dome/engine/kernels/winograd.hpp"

namespace dome::simd {

struct ConvGeom {
  int C, H, W;  // input image
  int K;        // kernel size (square)
  int OH, OW;   // valid output size
  int Q;        // output channels per register tile
  int groups;   // output channels padded = groups * Q
  int nvec;     // flat output vectors per channel: ceil(((OH-1)*W + OW) / lanes)
  int cstride;  // floats between output channels of the flat buffer (nvec * lanes)
};

struct GemmArgs {
  const float* a;
  long lda;
  int M, K;
  const float* packed_b;
  const float* bias;  // padded to panels * NR
  bool relu;
  float* c;
  long ldc;
};

struct KernelSet {
  Isa isa;
  int lanes;    // floats per vector
  int conv_p;   // output vectors per conv register tile
  int gemm_nr;  // gemm panel width (floats)
  void (*conv_flat)(const float* in, const ConvGeom& g, const float* packed, float* out);
  void (*pool2_bias_act)(const float* flat, int C, int cstride, int W, int OH, int OW,
                         const float* bias, bool relu, float* out);
  void (*bias_act)(const float* flat, int C, int cstride, int W, int OH, int OW, const float* bias,
                   bool relu, float* out);
  void (*gemm)(const GemmArgs& args, int panel_begin, int panel_end);
  // Winograd F(4x4, 5x5) convolution of one image with bias, optional ReLU
  // and 2x2 pool (winograd.hpp), C x H x W in, O x out_h x out_w out.
  // `packed` from wino_pack with NR = gemm_nr; scratch of wino_scratch_floats.
  void (*conv_winograd)(const float* in, const WinoGeom& g, const float* packed, const float* bias,
                        float* scratch, float* out);
  // Runs `iterations` rounds of 16 independent FMA chains; returns the FLOPs.
  double (*fma_peak_loop)(long iterations);
};

// nullptr for Isa::Scalar (the network then runs the reference kernels).
const KernelSet* kernel_set(Isa isa);
const KernelSet& avx2_kernels();
const KernelSet& avx512_kernels();

// Output channels per conv register tile for `out_channels`, and the number of
// groups that gives. The same choice for every ISA.
int conv_tile_q(int out_channels);

}  // namespace dome::simd
