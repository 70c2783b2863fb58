#include "dome/detect/normals.hpp"

#include <emmintrin.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dome/detect/grid_index.hpp"
#include "dome/detect/plane_fit.hpp"
#include "dome/engine/error.hpp"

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

// Sum of the four lanes, in double.
inline double hsum(__m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  return (static_cast<double>(f[0]) + f[1]) + (static_cast<double>(f[2]) + f[3]);
}

}  // namespace

std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points,
                                              double radius, ThreadPool& pool, double subsample,
                                              const std::vector<uint8_t>* wanted) {
  if (wanted && wanted->size() != points.size())
    throw Error("estimate_normals: the mask has " + std::to_string(wanted->size()) + " flags for " +
                std::to_string(points.size()) + " points");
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
  // Cells of 0.7 radius: a query reads 3-4 x 3-4 rows of 3-4 cells, few enough
  // ranges that the SIMD scan below, not the range bookkeeping, dominates.
  const GridIndex grid(src, radius * 0.7);
  const size_t m = grid.size();
  // The neighbours in grid order as coordinate arrays plus weights, padded
  // with 4 NaN points so a 4-wide load may run past a range's end (the lanes
  // past it are masked off).
  std::vector<float> X(m + 4, std::numeric_limits<float>::quiet_NaN()), Y(X), Z(X), W(m + 4, 0.f);
  for (size_t i = 0; i < m; ++i) {
    X[i] = grid.sorted_x()[i], Y[i] = grid.sorted_y()[i], Z[i] = grid.sorted_z()[i];
    W[i] = weight[static_cast<size_t>(grid.original()[i])];
  }
  const float r2 = static_cast<float>(radius * radius);
  const Eigen::Vector3f ext = Eigen::Vector3f::Constant(static_cast<float>(radius));
  const int chunk = 256;
  const int tasks = static_cast<int>((n + chunk - 1) / chunk);
  pool.parallel_for(tasks, [&](int task, int) {
    const size_t begin = static_cast<size_t>(task) * chunk, end = std::min(n, begin + chunk);
    const __m128 vr2 = _mm_set1_ps(r2);
    const __m128i lane = _mm_set_epi32(3, 2, 1, 0);
    for (size_t i = begin; i < end; ++i) {
      if (wanted && !(*wanted)[i]) continue;
      const Eigen::Vector3f q = points[i];
      const __m128 qx = _mm_set1_ps(q.x()), qy = _mm_set1_ps(q.y()), qz = _mm_set1_ps(q.z());
      // Weighted moments relative to the query point (small numbers), per
      // lane in float, summed across lanes in double.
      __m128 fc = _mm_setzero_ps(), fx = fc, fy = fc, fz = fc, fxx = fc, fxy = fc, fxz = fc,
             fyy = fc, fyz = fc, fzz = fc;
      grid.for_each_range(q - ext, q + ext, [&](uint32_t b, uint32_t e) {
        const __m128i ve = _mm_set1_epi32(static_cast<int>(e));
        for (uint32_t k = b; k < e; k += 4) {
          const __m128 dx = _mm_sub_ps(_mm_loadu_ps(&X[k]), qx);
          const __m128 dy = _mm_sub_ps(_mm_loadu_ps(&Y[k]), qy);
          const __m128 dz = _mm_sub_ps(_mm_loadu_ps(&Z[k]), qz);
          const __m128 d2 =
              _mm_add_ps(_mm_mul_ps(dx, dx), _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
          const __m128 in_range = _mm_castsi128_ps(
              _mm_cmplt_epi32(_mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), lane), ve));
          const __m128 keep = _mm_and_ps(_mm_cmplt_ps(d2, vr2), in_range);
          const __m128 w = _mm_and_ps(keep, _mm_loadu_ps(&W[k]));
          // Masked lanes must contribute 0, not NaN * 0.
          const __m128 mx = _mm_and_ps(keep, dx), my = _mm_and_ps(keep, dy),
                       mz = _mm_and_ps(keep, dz);
          const __m128 wx = _mm_mul_ps(w, mx), wy = _mm_mul_ps(w, my), wz = _mm_mul_ps(w, mz);
          fc = _mm_add_ps(fc, w);
          fx = _mm_add_ps(fx, wx), fy = _mm_add_ps(fy, wy), fz = _mm_add_ps(fz, wz);
          fxx = _mm_add_ps(fxx, _mm_mul_ps(wx, mx)), fxy = _mm_add_ps(fxy, _mm_mul_ps(wx, my));
          fxz = _mm_add_ps(fxz, _mm_mul_ps(wx, mz)), fyy = _mm_add_ps(fyy, _mm_mul_ps(wy, my));
          fyz = _mm_add_ps(fyz, _mm_mul_ps(wy, mz)), fzz = _mm_add_ps(fzz, _mm_mul_ps(wz, mz));
        }
      });
      const double cnt = hsum(fc), sx = hsum(fx), sy = hsum(fy), sz = hsum(fz);
      const double xx = hsum(fxx), xy = hsum(fxy), xz = hsum(fxz), yy = hsum(fyy), yz = hsum(fyz),
                   zz = hsum(fzz);
      if (cnt < 3) continue;
      const double mx = sx / cnt, my = sy / cnt, mz = sz / cnt;
      Eigen::Matrix3d C;
      C(0, 0) = xx / cnt - mx * mx;
      C(0, 1) = C(1, 0) = xy / cnt - mx * my;
      C(0, 2) = C(2, 0) = xz / cnt - mx * mz;
      C(1, 1) = yy / cnt - my * my;
      C(1, 2) = C(2, 1) = yz / cnt - my * mz;
      C(2, 2) = zz / cnt - mz * mz;
      Eigen::Vector3d nrm;
      if (!smallest_eigenvector(C, nrm)) {
        // Nearly repeated smallest eigenvalues: Eigen's closed form, then
        // its iterative solver if that fails too.
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(C);
        nrm = es.eigenvectors().col(0);
        if (!nrm.allFinite() || nrm.norm() < 1e-9) {
          es.compute(C);
          nrm = es.eigenvectors().col(0);
        }
      }
      if (nrm.allFinite() && nrm.norm() > 1e-9) normals[i] = nrm.normalized().cast<float>();
    }
  });
  return normals;
}

}  // namespace dome::detect
