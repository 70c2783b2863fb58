// The AVX-512 build of the finish kernels (finish_kernels.inc).
// Fused multiply-add contraction is off: every path gives the same bits.
#include <immintrin.h>

#include <cstdint>

#include "dome/encoders/finish_kernels.hpp"

namespace dome::grasp_detail {
namespace finish_avx512 {

#pragma GCC optimize("fp-contract=off")
#include "finish_kernels.inc"

}  // namespace finish_avx512

}  // namespace dome::grasp_detail
