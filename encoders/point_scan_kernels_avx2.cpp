// The AVX2 build of the point-scan kernel (point_scan_kernels.inc).
// Fused multiply-add contraction is off: every path gives the same events.
#include <immintrin.h>

#include <cstdint>

#include "dome/encoders/point_scan_kernels.hpp"

namespace dome::grasp_detail::point_scan_avx2 {

#pragma GCC optimize("fp-contract=off")
// Every CPU with this ISA has POPCNT (pop16 in the kernel uses it).
#pragma GCC target("popcnt")
#include "point_scan_kernels.inc"

}  // namespace dome::grasp_detail::point_scan_avx2
