// Baseline x86-64 (SSE2) build of the point-scan kernel and the choice of path.
#include "dome/encoders/point_scan_kernels.hpp"

#include <immintrin.h>

#include <cstdint>

namespace dome::grasp_detail {
namespace point_scan_scalar {

#pragma GCC optimize("fp-contract=off")
#include "point_scan_kernels.inc"

}  // namespace point_scan_scalar

const PointScanKernels& point_scan_kernels(Isa isa) {
  switch (isa) {
    case Isa::Avx512:
      return point_scan_avx512::kernels();
    case Isa::Avx2:
      return point_scan_avx2::kernels();
    case Isa::Scalar:
      break;
  }
  return point_scan_scalar::kernels();
}

const PointScanKernels& point_scan_kernels() {
  static const PointScanKernels& k = point_scan_kernels(active_isa());
  return k;
}

}  // namespace dome::grasp_detail
