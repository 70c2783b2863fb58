#include "dome/encoders/cloud.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <tuple>

#include "dome/engine/error.hpp"

namespace dome {

namespace {

struct Raw {
  float v[6];  // x y z nx ny nz
  uint32_t mask;
  uint32_t index;
};

void check_cameras(const std::vector<Eigen::Vector3d>& cameras, size_t points,
                   const std::vector<uint32_t>& masks) {
  if (cameras.empty()) throw Error("encoder cloud: at least one camera position is required");
  if (cameras.size() > 32) throw Error("encoder cloud: at most 32 camera positions are supported");
  for (const auto& c : cameras)
    if (!c.allFinite()) throw Error("encoder cloud: camera position is not finite");
  if (!masks.empty() && masks.size() != points)
    throw Error("encoder cloud: camera_masks has " + std::to_string(masks.size()) +
                " entries for " + std::to_string(points) + " points");
}

}  // namespace

EncoderCloud::EncoderCloud(const pcl::PointCloud<pcl::PointNormal>& cloud,
                           std::vector<Eigen::Vector3d> cameras,
                           const std::vector<uint32_t>& camera_masks)
    : cameras_(std::move(cameras)) {
  check_cameras(cameras_, cloud.size(), camera_masks);
  std::vector<float> packed(cloud.size() * 6);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    const float v[6] = {p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z};
    std::copy(v, v + 6, &packed[i * 6]);
  }
  build(packed.data(), 6, cloud.size(), camera_masks);
}

EncoderCloud::EncoderCloud(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
                           std::vector<Eigen::Vector3d> cameras,
                           const std::vector<uint32_t>& camera_masks)
    : cameras_(std::move(cameras)) {
  if (points.cols() != normals.cols())
    throw Error("encoder cloud: " + std::to_string(points.cols()) + " points but " +
                std::to_string(normals.cols()) + " normals");
  check_cameras(cameras_, static_cast<size_t>(points.cols()), camera_masks);
  std::vector<float> packed(static_cast<size_t>(points.cols()) * 6);
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    for (int k = 0; k < 3; ++k) {
      packed[i * 6 + k] = points(k, i);
      packed[i * 6 + 3 + k] = normals(k, i);
    }
  build(packed.data(), 6, static_cast<size_t>(points.cols()), camera_masks);
}

void EncoderCloud::build(const float* data, size_t stride, size_t n,
                         const std::vector<uint32_t>& masks) {
  if (n >= (1u << 31)) throw Error("encoder cloud: too many points");
  stats_.input_points = n;
  const uint32_t all_cameras = cameras_.size() >= 32 ? 0xFFFFFFFFu : ((1u << cameras_.size()) - 1u);
  std::vector<Raw> raw;
  raw.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const float* v = data + i * stride;
    bool finite = true;
    for (int k = 0; k < 6; ++k) finite = finite && std::isfinite(v[k]);
    if (!finite) {
      ++stats_.nonfinite_points;
      continue;
    }
    const double nn = double(v[3]) * v[3] + double(v[4]) * v[4] + double(v[5]) * v[5];
    if (!(nn >= 1e-12)) {
      ++stats_.zero_normals;
      continue;
    }
    Raw r;
    std::copy(v, v + 6, r.v);
    r.index = static_cast<uint32_t>(i);
    r.mask = masks.empty() ? all_cameras : (masks[i] & all_cameras);
    raw.push_back(r);
  }
  stats_.used_points = raw.size();
  if (raw.empty()) {
    cell_start_.assign(1, 0);
    return;
  }

  // Grid: about two points per cell on average for dense clouds, but cells of
  // at least 4 mm (finer buys nothing at GPD's 3 mm voxels) and at most 4M cells.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const Raw& r : raw)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(r.v[k]));
      hi[k] = std::max(hi[k], double(r.v[k]));
    }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-6);
  double cell = std::max(0.004, std::cbrt(extent.prod() / double(raw.size())) * 1.3);
  cell = std::min(cell, 0.02);
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) cells *= std::floor(extent[k] / cell) + 1;
    if (cells <= 4.0e6) break;
    cell *= 1.25;
  }
  origin_ = lo;
  inv_cell_ = 1.0 / cell;
  for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(std::floor(extent[k] * inv_cell_)) + 1;
  auto cell_of = [&](const Raw& r) {
    int c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = std::min(dims_[k] - 1, static_cast<int>((double(r.v[k]) - origin_[k]) * inv_cell_));
    return (static_cast<size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  };
  std::vector<size_t> cell_id(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) cell_id[i] = cell_of(raw[i]);
  std::vector<uint32_t> order(raw.size());
  std::iota(order.begin(), order.end(), 0u);
  // Sorting by cell, then by value, makes duplicates adjacent and the storage
  // order independent of the input order within a cell.
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (cell_id[a] != cell_id[b]) return cell_id[a] < cell_id[b];
    const Raw &ra = raw[a], &rb = raw[b];
    for (int k = 0; k < 6; ++k)
      if (ra.v[k] != rb.v[k]) return ra.v[k] < rb.v[k];
    return ra.mask < rb.mask;
  });
  const size_t total_cells = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
  cell_start_.assign(total_cells + 1, 0);
  for (size_t i = 0; i < order.size(); ++i) {
    const Raw& r = raw[order[i]];
    if (!x_.empty() && cell_id[order[i]] == cell_id[order[i - 1]]) {
      const Raw& prev = raw[order[i - 1]];
      if (std::equal(r.v, r.v + 6, prev.v) && r.mask == prev.mask) {
        ++weight_.back();
        input_index_.back() = std::max(input_index_.back(), r.index);
        continue;
      }
    }
    x_.push_back(r.v[0]);
    y_.push_back(r.v[1]);
    z_.push_back(r.v[2]);
    nx_.push_back(r.v[3]);
    ny_.push_back(r.v[4]);
    nz_.push_back(r.v[5]);
    weight_.push_back(1);
    mask_.push_back(r.mask);
    input_index_.push_back(r.index);
    ++cell_start_[cell_id[order[i]] + 1];
  }
  for (size_t c = 0; c < total_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  stats_.distinct_points = x_.size();
  uint32_t last = 0;
  for (const uint32_t i : input_index_) last = std::max(last, i);
  point_of_input_.assign(static_cast<size_t>(last) + 1, 0);
  for (size_t p = 0; p < input_index_.size(); ++p)
    point_of_input_[input_index_[p]] = static_cast<uint32_t>(p);
}

}  // namespace dome
