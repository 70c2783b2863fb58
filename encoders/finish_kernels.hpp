// The vector part of the end of a projection (grasp_image_finish.cpp): the
// normal channels' values |R_k . n| of the cells' winning points, compiled
// for baseline x86-64, AVX2 and AVX-512 (finish_kernels.inc; the normals
// loaded one by one into vectors, which was faster than gathers on the AMD
// cores measured). Double arithmetic with separate multiplies and
// adds in the scalar definition's order (no fused multiply-add), so every
// ISA gives the same bits; tests/encoders/finish_kernels_test compares
// them. Internal to the encoders.
#pragma once

#include <cstdint>

#include "dome/engine/isa.hpp"

namespace dome::grasp_detail {

struct FinishKernels {
  // For t < n, with n = (nx, ny, nz)[win[t]] as doubles:
  // m_k[t] = float(|(R[k][0] n_x + R[k][1] n_y) + R[k][2] n_z|), k = 0, 1, 2.
  // Returns the largest value written (0 if n == 0).
  float (*normal_values)(const uint32_t* win, int n, const float* nx, const float* ny,
                         const float* nz, const double R[3][3], float* m0, float* m1, float* m2);
  // out[t] = 1 - float(hsum[t] / count[t]) (the mean height's channel value;
  // count >= 1). Returns the largest value written (0 if n == 0).
  float (*height_values)(const double* hsum, const uint32_t* count, int n, float* out);
  // The box of n >= 1 cells given as padded positions
  // (row + 1) << bits | (col + 1): box[0..3] = first row, last row, first
  // column, last column.
  void (*box_of)(const int32_t* pos, int n, int bits, int box[4]);
};

const FinishKernels& finish_kernels(Isa isa);
const FinishKernels& finish_kernels();  // for active_isa()

namespace finish_scalar {
const FinishKernels& kernels();
}
namespace finish_avx2 {
const FinishKernels& kernels();
}
namespace finish_avx512 {
const FinishKernels& kernels();
}

}  // namespace dome::grasp_detail
