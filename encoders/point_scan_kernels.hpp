// The float pre-filter of the grasp-image encoder's point pass (grasp_image.cpp,
// the 12-, 3- and 4-channel images), written once (point_scan_kernels.inc)
// and compiled for baseline x86-64 (4 lanes), AVX2 (8) and AVX-512 (16)
// (point_scan_kernels*.cpp). It turns a contiguous range of cloud points into
// an ordered list of events for the caller's accumulation:
//  * Fast: the point is inside the cuboid and no face or cell border is
//    within float rounding; its raw cell indices and float heights are given.
//  * Exact: the caller runs GPD's double arithmetic on it (near a border, or
//    one of the last n % 4 points of the span).
// Only points within the radius and inside the grown pre-filter box give
// events (the box is 10 um wider than float rounding can matter, so the
// exact tests reject every other point).
// The events come in exactly the order of the encoder's original 4-lane SSE2
// loop (per group of four points from the span's start: its Exact points,
// then its Fast ones; the last n % 4 points at the end as Exact), so every
// per-cell sum is accumulated in the same order and the images keep their
// bits. All arithmetic is separate IEEE multiplies and adds (no fused
// multiply-add), so every ISA gives the same events;
// tests/encoders/point_scan_kernels_test compares them with a scalar model.
#pragma once

#include <cstdint>

#include "dome/engine/isa.hpp"

namespace dome::grasp_detail {

// One candidate's float constants (see FastSetup in grasp_image.cpp).
struct ScanSetup {
  const float* x;  // the cloud's coordinates (grid order)
  const float* y;
  const float* z;
  float s[3];            // sample
  float r2;              // squared neighbourhood radius (strict)
  float R[3][3];         // world -> hand rows
  float blo[3], bhi[3];  // pre-filter box (cuboid + closing region, grown)
  float lo[3], hi[3];    // cuboid
  float clo[3], chi[3];  // closing region
  float k[3];            // cells per metre
  int cell_axes;         // 2 (one projection) or 3
};

enum ScanKind : uint8_t { kScanFast = 0, kScanExact = 1 };

// Events, one array per field; capacity: the ranges' total length + 16
// (whole-vector stores may write up to 16 entries past the last event).
struct ScanEvents {
  uint32_t* index;
  uint8_t* kind;
  float* d2;
  int32_t* c[3];  // raw cell indices along hand x, y, z (Fast; not clamped)
  float* h[3];    // hand coordinate minus the cuboid's low face (Fast)
};

// Points [begin, end) of a span whose groups of four start at `begin` and
// whose points from `tail` on are the span's remainder (tail = span start +
// 4 * floor(n / 4) for the span's n points; a span may be given as several
// ranges split at multiples of four from its start, each with the span's tail).
struct ScanRange {
  uint32_t begin, end, tail;
};

struct PointScanKernels {
  // The ranges in order (one call per candidate and buffer-full: the
  // constants are set up once). Writes the events from `out` on (capacity:
  // see ScanEvents); returns their number, and adds to `closing`
  // the Fast points inside the closing region.
  int (*scan)(const ScanSetup& s, const ScanRange* ranges, int nranges, ScanEvents out,
              uint64_t& closing);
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
