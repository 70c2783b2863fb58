// The baseline x86-64 build of the image kernels (image_ops_kernels.inc,
// image_ops_u8_kernels.inc).
// Fused multiply-add contraction is off: every path gives the same bits.
#include <immintrin.h>

#include <cstdint>

#include "dome/encoders/image_ops.hpp"

namespace dome::image_ops::scalar_kernels {

#pragma GCC optimize("fp-contract=off")
#include "image_ops_kernels.inc"
#include "image_ops_u8_kernels.inc"

}  // namespace dome::image_ops::scalar_kernels
