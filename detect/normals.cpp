#include "dome/detect/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace dome::detect {

namespace {

// 21 bits per axis: cells of the grid relative to the cloud's minimum.
inline uint64_t cell_key(int x, int y, int z) {
  return (static_cast<uint64_t>(x) << 42) | (static_cast<uint64_t>(y) << 21) |
         static_cast<uint64_t>(z);
}

}  // namespace

std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points,
                                              double radius, ThreadPool& pool) {
  const size_t n = points.size();
  std::vector<Eigen::Vector3f> normals(
      n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  if (n == 0) return normals;
  Eigen::Vector3f lo = points[0];
  for (const auto& p : points) lo = lo.cwiseMin(p);
  // Cells a bit larger than the radius (never smaller: 27 cells must cover the ball);
  // grids too fine for 21 bits grow their cells.
  Eigen::Vector3f hi = points[0];
  for (const auto& p : points) hi = hi.cwiseMax(p);
  const double extent = (hi - lo).maxCoeff();
  const double cell = std::max(radius, extent / ((1 << 21) - 4));
  const float inv = static_cast<float>(1.0 / cell);
  std::vector<Eigen::Vector3i> cells(n);
  for (size_t i = 0; i < n; ++i) cells[i] = ((points[i] - lo) * inv).cast<int>();
  // Sort point indices by cell so every cell is a contiguous range.
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = cell_key(cells[i].x(), cells[i].y(), cells[i].z());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return keys[static_cast<size_t>(a)] != keys[static_cast<size_t>(b)]
               ? keys[static_cast<size_t>(a)] < keys[static_cast<size_t>(b)]
               : a < b;
  });
  std::vector<Eigen::Vector3f> sorted(n);
  for (size_t i = 0; i < n; ++i) sorted[i] = points[static_cast<size_t>(order[i])];
  std::unordered_map<uint64_t, std::pair<int, int>> ranges;
  ranges.reserve(n);
  for (size_t i = 0; i < n;) {
    size_t j = i;
    const uint64_t k = keys[static_cast<size_t>(order[i])];
    while (j < n && keys[static_cast<size_t>(order[j])] == k) ++j;
    ranges.emplace(k, std::make_pair(static_cast<int>(i), static_cast<int>(j)));
    i = j;
  }
  const float r2 = static_cast<float>(radius * radius);
  const int chunk = 256;
  const int tasks = static_cast<int>((n + chunk - 1) / chunk);
  pool.parallel_for(tasks, [&](int task, int) {
    const size_t begin = static_cast<size_t>(task) * chunk, end = std::min(n, begin + chunk);
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f q = points[i];
      const Eigen::Vector3i c = cells[i];
      // Moments relative to the query point: small numbers, stable in float
      // accumulation per cell and double across cells.
      double cnt = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const int x = c.x() + dx, y = c.y() + dy, z = c.z() + dz;
            if (x < 0 || y < 0 || z < 0) continue;
            const auto it = ranges.find(cell_key(x, y, z));
            if (it == ranges.end()) continue;
            float fc = 0, fx = 0, fy = 0, fz = 0, fxx = 0, fxy = 0, fxz = 0, fyy = 0, fyz = 0,
                  fzz = 0;
            for (int k = it->second.first; k < it->second.second; ++k) {
              const Eigen::Vector3f d = sorted[static_cast<size_t>(k)] - q;
              if (d.squaredNorm() > r2) continue;
              fc += 1;
              fx += d.x(), fy += d.y(), fz += d.z();
              fxx += d.x() * d.x(), fxy += d.x() * d.y(), fxz += d.x() * d.z();
              fyy += d.y() * d.y(), fyz += d.y() * d.z(), fzz += d.z() * d.z();
            }
            cnt += fc, sx += fx, sy += fy, sz += fz;
            xx += fxx, xy += fxy, xz += fxz, yy += fyy, yz += fyz, zz += fzz;
          }
      if (cnt < 3) continue;
      const double mx = sx / cnt, my = sy / cnt, mz = sz / cnt;
      Eigen::Matrix3d C;
      C(0, 0) = xx / cnt - mx * mx;
      C(0, 1) = C(1, 0) = xy / cnt - mx * my;
      C(0, 2) = C(2, 0) = xz / cnt - mx * mz;
      C(1, 1) = yy / cnt - my * my;
      C(1, 2) = C(2, 1) = yz / cnt - my * mz;
      C(2, 2) = zz / cnt - mz * mz;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C);
      Eigen::Vector3d nrm = es.eigenvectors().col(0);
      if (!nrm.allFinite() || nrm.norm() < 1e-9) {
        es.compute(C);  // the closed form can fail on near-degenerate spreads
        nrm = es.eigenvectors().col(0);
      }
      if (nrm.allFinite() && nrm.norm() > 1e-9) normals[i] = nrm.normalized().cast<float>();
    }
  });
  return normals;
}

}  // namespace dome::detect
