// The baseline x86-64 (SSE2) build of the finish kernels (finish_kernels.inc) and the
// choice of path.
// Fused multiply-add contraction is off: every path gives the same bits.
#include "dome/encoders/finish_kernels.hpp"

#include <immintrin.h>

#include <cstdint>

namespace dome::grasp_detail {
namespace finish_scalar {

#pragma GCC optimize("fp-contract=off")
#include "finish_kernels.inc"

}  // namespace finish_scalar

const FinishKernels& finish_kernels(Isa isa) {
  switch (isa) {
    case Isa::Avx512:
      return finish_avx512::kernels();
    case Isa::Avx2:
      return finish_avx2::kernels();
    case Isa::Scalar:
      break;
  }
  return finish_scalar::kernels();
}

const FinishKernels& finish_kernels() {
  static const FinishKernels& k = finish_kernels(active_isa());
  return k;
}

}  // namespace dome::grasp_detail
