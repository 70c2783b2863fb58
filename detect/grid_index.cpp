#include "dome/detect/grid_index.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dome/engine/error.hpp"

namespace dome::detect {

GridIndex::GridIndex(const std::vector<Eigen::Vector3f>& points, double cell, size_t max_cells) {
  if (!(cell > 0)) throw Error("grid index: cell size must be positive");
  if (points.empty()) return;
  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const auto& p : points) {
    if (!p.allFinite()) throw Error("grid index: non-finite point");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d extent = (hi - lo).cast<double>();
  // Grow the cells until the grid fits (a cloud spread over a large area).
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) cells *= std::floor(extent[k] / cell) + 1;
    if (cells <= static_cast<double>(max_cells)) break;
    cell *= 1.25;
  }
  origin_ = lo;
  inv_cell_ = static_cast<float>(1.0 / cell);
  cell_ = static_cast<float>(cell);
  for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(std::floor(extent[k] / cell)) + 1;
  const size_t n = points.size();
  std::vector<uint32_t> key(n);
  for (size_t i = 0; i < n; ++i) {
    int c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = std::min(dims_[k] - 1,
                      std::max(0, static_cast<int>((points[i][k] - origin_[k]) * inv_cell_)));
    key[i] = static_cast<uint32_t>(
        (static_cast<size_t>(c[2]) * static_cast<size_t>(dims_[1]) + static_cast<size_t>(c[1])) *
            static_cast<size_t>(dims_[0]) +
        static_cast<size_t>(c[0]));
  }
  const size_t cells =
      static_cast<size_t>(dims_[0]) * static_cast<size_t>(dims_[1]) * static_cast<size_t>(dims_[2]);
  // Counting sort by cell: stable, so points of a cell keep their input order.
  start_.assign(cells + 1, 0);
  for (uint32_t k : key) ++start_[k + 1];
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  sorted_.resize(n);
  original_.resize(n);
  xs_.resize(n);
  ys_.resize(n);
  zs_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t at = fill[key[i]]++;
    sorted_[at] = points[i];
    original_[at] = static_cast<int>(i);
    xs_[at] = points[i].x();
    ys_[at] = points[i].y();
    zs_[at] = points[i].z();
  }
}

void GridIndex::radius_search(const Eigen::Vector3f& q, double radius, std::vector<int>& indices,
                              std::vector<float>& sq_distances) const {
  indices.clear();
  sq_distances.clear();
  const float r = static_cast<float>(radius), r2 = r * r;
  const Eigen::Vector3f ext = Eigen::Vector3f::Constant(r);
  for_each_range(q - ext, q + ext, [&](uint32_t begin, uint32_t end) {
    for (uint32_t i = begin; i < end; ++i) {
      const float d2 = (sorted_[i] - q).squaredNorm();
      if (d2 < r2) {
        indices.push_back(original_[i]);
        sq_distances.push_back(d2);
      }
    }
  });
}

}  // namespace dome::detect
