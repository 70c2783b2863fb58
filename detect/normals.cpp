#include "dome/detect/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "dome/detect/grid_index.hpp"

namespace dome::detect {

namespace {

// The centroids of the points in cells of size h (in grid order) with their
// point counts: the neighbour set the plane fits are done over.
void cell_centroids(const std::vector<Eigen::Vector3f>& points, double h,
                    std::vector<Eigen::Vector3f>& c, std::vector<float>& w) {
  const GridIndex fine(points, h);
  const auto& s = fine.sorted();
  // Every cell is a contiguous run of the sorted points; a box query the size
  // of the whole cloud visits all rows, and within a row cells are split by
  // their x index.
  const float inv = static_cast<float>(1.0 / h);
  Eigen::Vector3f lo = s[0];
  for (const auto& p : s) lo = lo.cwiseMin(p);
  size_t i = 0;
  while (i < s.size()) {
    size_t j = i;
    const Eigen::Vector3i cell = ((s[i] - lo) * inv).cast<int>();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (j < s.size() && ((s[j] - lo) * inv).cast<int>() == cell) sum += s[j++].cast<double>();
    c.push_back((sum / static_cast<double>(j - i)).cast<float>());
    w.push_back(static_cast<float>(j - i));
    i = j;
  }
}

}  // namespace

std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points,
                                              double radius, ThreadPool& pool, double subsample) {
  const size_t n = points.size();
  std::vector<Eigen::Vector3f> normals(
      n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  if (n == 0) return normals;
  std::vector<Eigen::Vector3f> src;
  std::vector<float> weight;
  if (subsample > 0) {
    cell_centroids(points, subsample, src, weight);
  } else {
    src = points;
    weight.assign(n, 1.f);
  }
  // Cells of half the radius: a query reads 5 x 5 rows of 5 cells.
  const GridIndex grid(src, radius / 2);
  const auto& sorted = grid.sorted();
  std::vector<float> w(sorted.size());
  for (size_t i = 0; i < sorted.size(); ++i) w[i] = weight[static_cast<size_t>(grid.original()[i])];
  const float r2 = static_cast<float>(radius * radius);
  const Eigen::Vector3f ext = Eigen::Vector3f::Constant(static_cast<float>(radius));
  const int chunk = 256;
  const int tasks = static_cast<int>((n + chunk - 1) / chunk);
  pool.parallel_for(tasks, [&](int task, int) {
    const size_t begin = static_cast<size_t>(task) * chunk, end = std::min(n, begin + chunk);
    for (size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f q = points[i];
      // Weighted moments relative to the query point (small numbers: float
      // sums per run, double across runs).
      double cnt = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      grid.for_each_range(q - ext, q + ext, [&](uint32_t b, uint32_t e) {
        float fc = 0, fx = 0, fy = 0, fz = 0, fxx = 0, fxy = 0, fxz = 0, fyy = 0, fyz = 0, fzz = 0;
        for (uint32_t k = b; k < e; ++k) {
          const Eigen::Vector3f d = sorted[k] - q;
          if (d.squaredNorm() >= r2) continue;
          const float m = w[k];
          fc += m;
          fx += m * d.x(), fy += m * d.y(), fz += m * d.z();
          fxx += m * d.x() * d.x(), fxy += m * d.x() * d.y(), fxz += m * d.x() * d.z();
          fyy += m * d.y() * d.y(), fyz += m * d.y() * d.z(), fzz += m * d.z() * d.z();
        }
        cnt += fc, sx += fx, sy += fy, sz += fz;
        xx += fxx, xy += fxy, xz += fxz, yy += fyy, yz += fyz, zz += fzz;
      });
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
