// AVX2 build of the occlusion kernels (occlusion_kernels.inc). Fused
// multiply-add contraction is off: the results must equal the baseline path's.
#include <immintrin.h>

#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail::occlusion_avx2 {

#pragma GCC optimize("fp-contract=off")
#include "occlusion_kernels.inc"

}  // namespace dome::grasp_detail::occlusion_avx2
