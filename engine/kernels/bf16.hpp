// Opt-in AVX-512 BF16 convolution (NetworkOptions::bf16): activations and
// weights rounded to bfloat16 (round to nearest even), products summed in
// fp32 by vdpbf16ps, two input channels per instruction, so twice the
// multiply-adds per instruction of the fp32 kernel. Results differ from fp32
// by the rounding of the operands (about 2^-9 relative per product); the
// reference twin below defines them exactly up to fp32 summation order.
//
// Layout: "pairs" hold two channels interleaved per 32-bit word: word i of
// pair plane cp = bf16(x[2cp][i]) | bf16(x[2cp+1][i]) << 16 (a zero channel
// pads an odd count). conv_flat_bf16 has conv_flat's contract (simd.hpp) with
// the input in pairs and weights packed [group][cp][ky*K+kx][q] as pairs of
// (w[o][2cp], w[o][2cp+1]).
#pragma once

#include <cstdint>

#include "dome/engine/kernels/simd.hpp"

namespace dome::simd {

// True if the CPU has AVX-512 F and BF16 (and the kernels were built).
bool bf16_supported();

// Round to the nearest bfloat16, ties to even (NaN stays NaN): bit pattern,
// and as a float. The definition the kernels follow.
uint16_t bf16_bits(float x);
float bf16_round(float x);

// C planes of hw floats -> (C + 1) / 2 pair planes of hw words. AVX-512.
void to_bf16_pairs(const float* in, int C, long hw, uint32_t* out);
// Packs OIHW weights (O x C x K x K) for conv_flat_bf16 with Q channels per
// group: groups * ((C + 1) / 2) * K * K * Q words. Baseline code.
void pack_conv_bf16(const float* w, int O, int C, int K, int Q, uint32_t* out);
// The convolution, AVX-512 BF16 (g.C is the channel count, not pairs).
void conv_flat_bf16(const uint32_t* pairs, const ConvGeom& g, const uint32_t* packed, float* out);

}  // namespace dome::simd
