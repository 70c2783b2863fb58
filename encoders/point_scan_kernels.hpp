// The point pass of the grasp-image encoder (grasp_image.cpp, every image
// kind), written once (point_scan_kernels.inc) and compiled for baseline
// x86-64 (4 lanes), AVX2 (8) and AVX-512 (16) (point_scan_kernels*.cpp). It
// turns contiguous ranges of cloud points into ready-to-use events, so that
// the caller's loop is only the per-cell scatter update:
//  * Fast: the point is inside the cuboid and no face or cell border is
//    within float rounding. Given: its point index, per projection its cell
//    (row-major S x S, GPD's row flip, cell indices clamped to S - 1), the
//    64-bit farthest-wins key (2^63 | (float bits of d^2) << 32 | input
//    index: nonzero, so an accumulator's key 0 means untouched), its
//    weight, and per projection weight * height value in double
//    (double(weight) * (double(float height) * (1 / cuboid size))).
//  * Exact: the caller runs GPD's double arithmetic on it (a face of the
//    cuboid or closing region within float rounding, or the point inside the
//    cuboid with a cell border within float rounding). Given: point index and
//    float d^2.
//  * Neighbours (when asked, 15ch): every point within the radius, whether
//    or not it is near the cuboid.
// Only points within the radius and inside the grown pre-filter box give Fast
// or Exact events (the box is 10 um wider than float rounding can matter, so
// the exact tests reject every other point). Each of the three lists is in
// point order (ranges in the order given). All arithmetic is separate IEEE
// operations (no fused multiply-add), so every ISA gives the same events;
// tests/encoders/point_scan_kernels_test compares them with a scalar model.
// The caller accumulates per call the Fast events, then the Exact points it
// keeps (appended to the Fast arrays): that order fixes the height sums.
#pragma once

#include <cstdint>

#include "dome/engine/isa.hpp"

namespace dome::grasp_detail {

// One candidate's constants (set up in grasp_image.cpp's encode_one).
struct ScanSetup {
  const float* x;  // the cloud's coordinates (grid order)
  const float* y;
  const float* z;
  const uint32_t* weight;       // multiplicity per point
  const uint32_t* input_index;  // position in the input per point (key tie-break)
  float s[3];                   // sample
  float r2;                     // squared neighbourhood radius (strict)
  float R[3][3];                // world -> hand rows
  float blo[3], bhi[3];         // pre-filter box (cuboid + closing region, grown)
  float lo[3], hi[3];           // cuboid
  float clo[3], chi[3];         // closing region
  float k[3];                   // cells per metre
  double iu[3];                 // 1 / cuboid size along x, y, z (height values)
  int size;                     // S, cells per image side
  int projections;              // 1 (projection 0 only) or 3
  bool heights;                 // fill ScanEvents::height
  bool neighbours;              // fill ScanEvents::neighbour
};

// Event arrays, one per field; capacity of each: the call's total range
// length + 16 (whole-vector stores may write up to 16 entries past the end).
struct ScanEvents {
  // Fast events.
  uint32_t* index;
  int32_t* cell[3];  // projection p's cell (p < projections)
  uint64_t* key;
  uint32_t* weight;
  double* height[3];  // projection p's weight * value (if heights)
  // Exact events.
  uint32_t* exact;
  float* exact_d2;
  // Points within the radius (if neighbours).
  uint32_t* neighbour;
};

// Bit 63 of every key (squared distances are >= +0, so their float bits
// leave it free).
constexpr uint64_t kScanKeyBit = uint64_t{1} << 63;

struct ScanRange {
  uint32_t begin, end;
};

struct ScanCounts {
  int fast = 0, exact = 0, neighbours = 0;
  uint64_t closing = 0;  // Fast-decided points inside the closing region
};

struct PointScanKernels {
  // The ranges in order (one call per candidate and buffer-full: the
  // constants are set up once). Writes the events from the start of `out`'s
  // arrays and returns their numbers.
  ScanCounts (*scan)(const ScanSetup& s, const ScanRange* ranges, int nranges, ScanEvents out);
};

const PointScanKernels& point_scan_kernels(Isa isa);
const PointScanKernels& point_scan_kernels();  // for active_isa()

namespace point_scan_scalar {
const PointScanKernels& kernels();
}
namespace point_scan_avx2 {
const PointScanKernels& kernels();
}
namespace point_scan_avx512 {
const PointScanKernels& kernels();
}

}  // namespace dome::grasp_detail
