// A point cloud with normals, prepared once for the encoders: points with a
// NaN/inf coordinate or normal and points with a zero normal are skipped and
// counted, exact duplicates (same position, normal and camera mask; GPD's
// voxelization leaves many) are merged into one point with a multiplicity, and
// the points are sorted into a uniform grid so that a candidate visits only the
// grid rows that overlap its cuboid. Immutable after construction, so any
// number of threads may encode from it at once.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dome {

struct CloudStats {
  size_t input_points = 0;
  size_t nonfinite_points = 0;  // NaN/inf position or normal: skipped
  size_t zero_normals = 0;      // normal shorter than 1e-6: skipped
  size_t used_points = 0;       // input - skipped (duplicates included)
  size_t distinct_points = 0;   // after merging exact duplicates
};

class EncoderCloud {
 public:
  // cameras: sensor positions (GPD's camera_position; default the origin).
  // camera_masks: optional, one per input point, bit c set if camera c saw
  // the point (GPD's camera source); empty = every camera saw every point.
  explicit EncoderCloud(const pcl::PointCloud<pcl::PointNormal>& cloud,
                        std::vector<Eigen::Vector3d> cameras = {Eigen::Vector3d::Zero()},
                        const std::vector<uint32_t>& camera_masks = {});
  EncoderCloud(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
               std::vector<Eigen::Vector3d> cameras = {Eigen::Vector3d::Zero()},
               const std::vector<uint32_t>& camera_masks = {});

  const CloudStats& stats() const { return stats_; }
  const std::vector<Eigen::Vector3d>& cameras() const { return cameras_; }
  size_t size() const { return x_.size(); }

  // Structure-of-arrays storage in grid order.
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }
  const float* nx() const { return nx_.data(); }
  const float* ny() const { return ny_.data(); }
  const float* nz() const { return nz_.data(); }
  const uint32_t* weight() const { return weight_.data(); }  // multiplicity
  const uint32_t* mask() const { return mask_.data(); }      // camera mask
  // Position in the input (the largest of merged duplicates). GPD's
  // neighbour order breaks distance ties by it.
  const uint32_t* input_index() const { return input_index_.data(); }

  // Calls fn(begin, end) for contiguous point ranges that together hold every
  // point inside the axis-aligned box [lo, hi] (and possibly some outside).
  template <typename Fn>
  void for_each_span(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Fn&& fn) const {
    if (x_.empty()) return;
    int a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      const double fa = (lo[k] - origin_[k]) * inv_cell_;
      const double fb = (hi[k] - origin_[k]) * inv_cell_;
      if (!(fb >= 0) || !(fa < dims_[k])) return;  // also rejects NaN
      a[k] = fa < 0 ? 0 : static_cast<int>(fa);
      b[k] = fb >= dims_[k] - 1 ? dims_[k] - 1 : static_cast<int>(fb);
    }
    for (int iz = a[2]; iz <= b[2]; ++iz)
      for (int iy = a[1]; iy <= b[1]; ++iy) {
        const size_t row = (static_cast<size_t>(iz) * dims_[1] + iy) * dims_[0];
        const uint32_t begin = cell_start_[row + a[0]], end = cell_start_[row + b[0] + 1];
        if (begin < end) fn(begin, end);
      }
  }

 private:
  void build(const float* xyz_normals, size_t stride, size_t n, const std::vector<uint32_t>& masks);

  CloudStats stats_;
  std::vector<Eigen::Vector3d> cameras_;
  std::vector<float> x_, y_, z_, nx_, ny_, nz_;
  std::vector<uint32_t> weight_, mask_, input_index_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double inv_cell_ = 1;
  int dims_[3] = {0, 0, 0};
  std::vector<uint32_t> cell_start_;  // dims product + 1 entries
};

}  // namespace dome
