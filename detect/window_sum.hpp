// The per-sample step of the proposal net's shared conv1
// (detect/proposal_net.hpp): one output channel of one sample is the sum of
// three C x C windows (row stride ld) of the views' response planes, 2x2 max
// pooled, plus the bias, optionally ReLU'd: dst is (C/2) x (C/2).
// window_sum_pool2 picks the AVX-512 version when the active ISA is AVX-512
// (same arithmetic, same order: bit-identical to the plain version).
#pragma once

namespace dome::detect {

void window_sum_pool2(const float* w0, const float* w1, const float* w2, long ld, int C, float bias,
                      bool relu, float* dst);
void window_sum_pool2_plain(const float* w0, const float* w1, const float* w2, long ld, int C,
                            float bias, bool relu, float* dst);
// AVX-512 version (window_sum_avx512.cpp); call only on AVX-512 CPUs.
void window_sum_pool2_avx512(const float* w0, const float* w1, const float* w2, long ld, int C,
                             float bias, bool relu, float* dst);

}  // namespace dome::detect
