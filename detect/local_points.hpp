// The neighbourhood of a sample as coordinate arrays relative to the sample
// (structure of arrays, NaN-padded to whole SIMD blocks): what the hand
// search of detect/hand_search.hpp scans once per hand orientation. Gathered
// straight from the grid's sorted coordinate arrays with SSE2, with the same
// float arithmetic as ProcessedCloud::radius_search, so the point set is the
// same bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "dome/detect/grid_index.hpp"

namespace dome::detect {

struct LocalPoints {
  static constexpr size_t kBlock = 4;  // SSE lanes; size() is padded to a multiple
  std::vector<float> dx, dy, dz;       // point - sample
  std::vector<int> index;              // index in the cloud (-1 in the padding)
  size_t count = 0;                    // real points (the rest is padding)
  size_t padded() const { return (count + kBlock - 1) / kBlock * kBlock; }
};

// Points p with |p - sample|^2 < radius^2 (float, like radius_search) and,
// if slab_axis is given, |slab_axis . (p - sample)| < slab_limit, in grid
// order. Reuses out's storage (no allocation once it has grown).
void gather_local(const GridIndex& grid, const Eigen::Vector3f& sample, float radius,
                  const Eigen::Vector3f* slab_axis, float slab_limit, LocalPoints& out);

}  // namespace dome::detect
