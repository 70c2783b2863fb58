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
#include <algorithm>
#include <cmath>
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
  // The inverse: point_of_input()[input_index()[i]] == i (other entries 0).
  // The encoders keep only a cell's largest key, whose low 32 bits are the
  // winning point's input index.
  const uint32_t* point_of_input() const { return point_of_input_.data(); }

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

  // Like for_each_span, restricted to the oriented box {p : lo <= R (p - s) <= hi}
  // intersected with [wlo, whi]: per grid row, only the cells whose x-range can
  // meet the box (a conservative bound per box face pair).
  template <typename Fn>
  void for_each_span_in_box(const double R[3][3], const double s[3], const double lo[3],
                            const double hi[3], const Eigen::Vector3d& wlo,
                            const Eigen::Vector3d& whi, Fn&& fn) const {
    if (x_.empty()) return;
    int a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      const double fa = (wlo[k] - origin_[k]) * inv_cell_;
      const double fb = (whi[k] - origin_[k]) * inv_cell_;
      if (!(fb >= 0) || !(fa < dims_[k])) return;
      a[k] = fa < 0 ? 0 : static_cast<int>(fa);
      b[k] = fb >= dims_[k] - 1 ? dims_[k] - 1 : static_cast<int>(fb);
    }
    // Per box axis k, 1 / R_k0: multiplying instead of dividing moves a bound
    // by ~1e-16 relative, far inside the 1e-9-cell slack below.
    double inv[3];
    bool flat[3];
    for (int k = 0; k < 3; ++k) {
      flat[k] = std::fabs(R[k][0]) < 1e-12;
      inv[k] = flat[k] ? 0.0 : 1.0 / R[k][0];
    }
    const double cell = 1.0 / inv_cell_;
    const double x_lo = wlo[0] - s[0], x_hi = whi[0] - s[0];
    const double x_org = s[0] - origin_[0];
    for (int iz = a[2]; iz <= b[2]; ++iz) {
      const double z0 = origin_[2] + iz * cell - s[2], z1 = z0 + cell;
      double zmn[3], zmx[3];
      for (int k = 0; k < 3; ++k) {
        zmn[k] = std::min(R[k][2] * z0, R[k][2] * z1);
        zmx[k] = std::max(R[k][2] * z0, R[k][2] * z1);
      }
      for (int iy = a[1]; iy <= b[1]; ++iy) {
        const size_t row = (static_cast<size_t>(iz) * dims_[1] + iy) * dims_[0];
        // Most rows of a surface scan's box hold no point: two loads decide.
        if (cell_start_[row + a[0]] == cell_start_[row + b[0] + 1]) continue;
        const double y0 = origin_[1] + iy * cell - s[1], y1 = y0 + cell;
        double xmin = x_lo, xmax = x_hi;
        bool empty = false;
        for (int k = 0; k < 3; ++k) {
          // Range of R_k1 dy + R_k2 dz over the row's cross-section.
          const double mn = std::min(R[k][1] * y0, R[k][1] * y1) + zmn[k];
          const double mx = std::max(R[k][1] * y0, R[k][1] * y1) + zmx[k];
          // Need R_k0 dx + mn <= hi_k and R_k0 dx + mx >= lo_k.
          if (flat[k]) {
            empty = empty || mn > hi[k] || mx < lo[k];
          } else if (inv[k] > 0) {
            xmax = std::min(xmax, (hi[k] - mn) * inv[k]);
            xmin = std::max(xmin, (lo[k] - mx) * inv[k]);
          } else {
            xmin = std::max(xmin, (hi[k] - mn) * inv[k]);
            xmax = std::min(xmax, (lo[k] - mx) * inv[k]);
          }
        }
        if (empty || xmin > xmax) continue;
        // Grid cells [ia, ib] along x (floor without a libm call: a bound
        // below a[0] or above b[0] is clamped first).
        const double fa = (xmin + x_org) * inv_cell_ - 1e-9;
        const double fb = (xmax + x_org) * inv_cell_ + 1e-9;
        if (!(fb >= a[0]) || !(fa < b[0] + 1)) continue;
        const int ia = fa <= a[0] ? a[0] : static_cast<int>(fa);
        const int ib = fb >= b[0] ? b[0] : static_cast<int>(fb);
        if (ia > ib) continue;
        const uint32_t begin = cell_start_[row + ia], end = cell_start_[row + ib + 1];
        if (begin < end) fn(begin, end);
      }
    }
  }

 private:
  void build(const float* xyz_normals, size_t stride, size_t n, const std::vector<uint32_t>& masks);

  CloudStats stats_;
  std::vector<Eigen::Vector3d> cameras_;
  std::vector<float> x_, y_, z_, nx_, ny_, nz_;
  std::vector<uint32_t> weight_, mask_, input_index_, point_of_input_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double inv_cell_ = 1;
  int dims_[3] = {0, 0, 0};
  std::vector<uint32_t> cell_start_;  // dims product + 1 entries
};

}  // namespace dome
