// A uniform grid over a point set for radius searches: points sorted by cell
// (z, then y, then x), so that the cells of one grid row form one contiguous
// range and a query reads a few contiguous runs of memory. Faster than a
// kd-tree for the dense, radius-bounded queries of grasp detection, and the
// result order (by cell, then by point index) is deterministic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dome::detect {

class GridIndex {
 public:
  GridIndex() = default;
  // cell: edge length of a grid cell (grown if the grid would exceed
  // max_cells cells).
  GridIndex(const std::vector<Eigen::Vector3f>& points, double cell,
            size_t max_cells = size_t(1) << 23);

  size_t size() const { return sorted_.size(); }
  // Points in grid order and their indices in the input.
  const std::vector<Eigen::Vector3f>& sorted() const { return sorted_; }
  const std::vector<int>& original() const { return original_; }
  // The same points as separate coordinate arrays (for SIMD scans).
  const float* sorted_x() const { return xs_.data(); }
  const float* sorted_y() const { return ys_.data(); }
  const float* sorted_z() const { return zs_.data(); }

  // Calls fn(begin, end) for ranges of sorted() that together hold every
  // point of the axis-aligned box [lo, hi] (and possibly a few outside it).
  template <typename Fn>
  void for_each_range(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, Fn&& fn) const {
    if (sorted_.empty()) return;
    int a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      const float fa = (lo[k] - origin_[k]) * inv_cell_, fb = (hi[k] - origin_[k]) * inv_cell_;
      if (!(fb >= 0) || !(fa < static_cast<float>(dims_[k]))) return;
      a[k] = fa < 0 ? 0 : static_cast<int>(fa);
      b[k] = fb >= static_cast<float>(dims_[k] - 1) ? dims_[k] - 1 : static_cast<int>(fb);
    }
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y) {
        const size_t row =
            (static_cast<size_t>(z) * static_cast<size_t>(dims_[1]) + static_cast<size_t>(y)) *
            static_cast<size_t>(dims_[0]);
        const uint32_t begin = start_[row + static_cast<size_t>(a[0])];
        const uint32_t end = start_[row + static_cast<size_t>(b[0]) + 1];
        if (begin < end) fn(begin, end);
      }
  }

  // The grid's geometry: cell (x, y, z) covers origin + cell_size * [x, x + 1)
  // (per axis; points beyond the last cell are clamped into it).
  const Eigen::Vector3f& origin() const { return origin_; }
  float cell_size() const { return cell_; }
  int dim(int axis) const { return dims_[axis]; }
  // The range of sorted() holding cells x0..x1 (inclusive, clamped to the
  // grid) of row (y, z), both inside the grid.
  void row_range(int y, int z, int x0, int x1, uint32_t& begin, uint32_t& end) const {
    x0 = x0 < 0 ? 0 : x0;
    x1 = x1 >= dims_[0] ? dims_[0] - 1 : x1;
    if (x1 < x0) {
      begin = end = 0;
      return;
    }
    const size_t row =
        (static_cast<size_t>(z) * static_cast<size_t>(dims_[1]) + static_cast<size_t>(y)) *
        static_cast<size_t>(dims_[0]);
    begin = start_[row + static_cast<size_t>(x0)];
    end = start_[row + static_cast<size_t>(x1) + 1];
  }

  // Input indices of the points within `radius` of q (strictly closer than
  // radius, like PCL), in grid order; sq_distances alongside.
  void radius_search(const Eigen::Vector3f& q, double radius, std::vector<int>& indices,
                     std::vector<float>& sq_distances) const;

 private:
  std::vector<Eigen::Vector3f> sorted_;
  std::vector<int> original_;
  std::vector<float> xs_, ys_, zs_;
  std::vector<uint32_t> start_;  // per cell (x fastest), plus one
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float inv_cell_ = 1, cell_ = 1;
  int dims_[3] = {0, 0, 0};
};

}  // namespace dome::detect
