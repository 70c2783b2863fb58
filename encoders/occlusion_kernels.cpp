// Baseline x86-64 build of the occlusion kernels and the choice of path.
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail {
namespace occlusion_scalar {

#pragma GCC optimize("fp-contract=off")
#include "occlusion_kernels.inc"

}  // namespace occlusion_scalar

const OcclusionKernels& occlusion_kernels(Isa isa) {
  switch (isa) {
    case Isa::Avx512:
      return occlusion_avx512::kernels();
    case Isa::Avx2:
      return occlusion_avx2::kernels();
    case Isa::Scalar:
      break;
  }
  return occlusion_scalar::kernels();
}

const OcclusionKernels& occlusion_kernels() {
  static const OcclusionKernels& k = occlusion_kernels(active_isa());
  return k;
}

}  // namespace dome::grasp_detail
