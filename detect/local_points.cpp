#include "dome/detect/local_points.hpp"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dome::detect {

namespace {

// Grows the arrays to hold at least n entries (geometric, so rarely).
void reserve_points(LocalPoints& out, size_t n) {
  if (out.dx.size() >= n) return;
  const size_t m = std::max(n, out.dx.size() * 2);
  out.dx.resize(m);
  out.dy.resize(m);
  out.dz.resize(m);
  out.index.resize(m);
}

}  // namespace

namespace {

// [min, max] of c * v over v in [a, b] (0 if c is 0, whatever a and b).
inline void scaled_range(double c, double a, double b, double& lo, double& hi) {
  if (c == 0) {
    lo = hi = 0;
    return;
  }
  lo = std::min(c * a, c * b);
  hi = std::max(c * a, c * b);
}

// Distance from 0 to the interval [a, b].
inline double gap(double a, double b) { return a > 0 ? a : (b < 0 ? -b : 0); }

// Appends the points of sorted() range [begin, end) that pass the exact
// tests (SSE2 for whole blocks of 4, scalar for the rest).
struct Scan {
  const float *X, *Y, *Z;
  const int* orig;
  __m128 vqx, vqy, vqz, vr2, vlim, c0, c1, c2, abs_mask;
  float qx, qy, qz, r2, lim;
  Eigen::Vector3f c;

  void run(uint32_t begin, uint32_t end, LocalPoints& out) const {
    reserve_points(out, out.count + (end - begin) + LocalPoints::kBlock);
    float* ox = out.dx.data();
    float* oy = out.dy.data();
    float* oz = out.dz.data();
    int* oi = out.index.data();
    size_t n = out.count;
    uint32_t i = begin;
    // Same expressions as Eigen's (p - q).squaredNorm() and c.dot(p - q):
    // x0 + (x1 + x2), so the accepted set is radius_search's exactly.
    for (; i + 4 <= end; i += 4) {
      const __m128 dx = _mm_sub_ps(_mm_loadu_ps(X + i), vqx);
      const __m128 dy = _mm_sub_ps(_mm_loadu_ps(Y + i), vqy);
      const __m128 dz = _mm_sub_ps(_mm_loadu_ps(Z + i), vqz);
      const __m128 d2 =
          _mm_add_ps(_mm_mul_ps(dx, dx), _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
      const __m128 s =
          _mm_add_ps(_mm_mul_ps(c0, dx), _mm_add_ps(_mm_mul_ps(c1, dy), _mm_mul_ps(c2, dz)));
      const __m128 keep =
          _mm_and_ps(_mm_cmplt_ps(d2, vr2), _mm_cmplt_ps(_mm_and_ps(s, abs_mask), vlim));
      int m = _mm_movemask_ps(keep);
      if (!m) continue;
      alignas(16) float tx[4], ty[4], tz[4];
      _mm_store_ps(tx, dx);
      _mm_store_ps(ty, dy);
      _mm_store_ps(tz, dz);
      while (m) {
        const int j = __builtin_ctz(static_cast<unsigned>(m));
        m &= m - 1;
        ox[n] = tx[j], oy[n] = ty[j], oz[n] = tz[j], oi[n] = orig[i + static_cast<uint32_t>(j)];
        ++n;
      }
    }
    for (; i < end; ++i) {
      const float dx = X[i] - qx, dy = Y[i] - qy, dz = Z[i] - qz;
      const float d2 = dx * dx + (dy * dy + dz * dz);
      const float s = c.x() * dx + (c.y() * dy + c.z() * dz);
      if (d2 < r2 && std::fabs(s) < lim) {
        ox[n] = dx, oy[n] = dy, oz[n] = dz, oi[n] = orig[i];
        ++n;
      }
    }
    out.count = n;
  }
};

}  // namespace

void gather_local(const GridIndex& grid, const Eigen::Vector3f& sample, float radius,
                  const Eigen::Vector3f* slab_axis, float slab_limit, LocalPoints& out) {
  out.count = 0;
  Scan scan;
  scan.X = grid.sorted_x();
  scan.Y = grid.sorted_y();
  scan.Z = grid.sorted_z();
  scan.orig = grid.original().data();
  scan.r2 = radius * radius;
  scan.qx = sample.x(), scan.qy = sample.y(), scan.qz = sample.z();
  // Without a slab, an axis of zero and an infinite limit accept everything.
  scan.c = slab_axis ? *slab_axis : Eigen::Vector3f::Zero();
  scan.lim = slab_axis ? slab_limit : std::numeric_limits<float>::infinity();
  scan.vqx = _mm_set1_ps(scan.qx), scan.vqy = _mm_set1_ps(scan.qy), scan.vqz = _mm_set1_ps(scan.qz);
  scan.vr2 = _mm_set1_ps(scan.r2), scan.vlim = _mm_set1_ps(scan.lim);
  scan.c0 = _mm_set1_ps(scan.c.x()), scan.c1 = _mm_set1_ps(scan.c.y()),
  scan.c2 = _mm_set1_ps(scan.c.z());
  scan.abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));

  if (grid.size() > 0) {
    // Rows of cells (along x) that can hold an accepted point: those meeting
    // the sphere and, with a slab, the slab; within a row only the x range
    // meeting both is read. Conservative: the bounds are widened by a margin
    // far above float rounding, the exact tests above decide.
    const double h = grid.cell_size(), margin = 1e-4;
    const Eigen::Vector3d o = grid.origin().cast<double>(), q = sample.cast<double>();
    const double R = static_cast<double>(radius) + margin;
    const double L = slab_axis ? static_cast<double>(slab_limit) + margin : 0;
    const Eigen::Vector3d c = scan.c.cast<double>();
    const double inf = std::numeric_limits<double>::infinity();
    auto cell_of = [&](int k, double v) { return static_cast<int>(std::floor((v - o[k]) / h)); };
    // Cell k along an axis spans [lo, hi]; the end cells also hold the
    // points clamped into them.
    auto bounds = [&](int axis, int k, double& lo, double& hi) {
      lo = k == 0 ? -inf : o[axis] + k * h - margin - q[axis];
      hi = k == grid.dim(axis) - 1 ? inf : o[axis] + (k + 1) * h + margin - q[axis];
    };
    const int z0 = std::max(0, cell_of(2, q.z() - R)),
              z1 = std::min(grid.dim(2) - 1, cell_of(2, q.z() + R));
    const int y0 = std::max(0, cell_of(1, q.y() - R)),
              y1 = std::min(grid.dim(1) - 1, cell_of(1, q.y() + R));
    for (int z = z0; z <= z1; ++z) {
      double zl, zh;
      bounds(2, z, zl, zh);
      const double ez = gap(zl, zh);
      if (ez > R) continue;
      double tzl, tzh;
      scaled_range(c.z(), zl, zh, tzl, tzh);
      for (int y = y0; y <= y1; ++y) {
        double yl, yh;
        bounds(1, y, yl, yh);
        const double ey = gap(yl, yh);
        const double rem = R * R - ey * ey - ez * ez;
        if (rem < 0) continue;
        const double chord = std::sqrt(rem);
        double xl = -chord, xh = chord;
        if (slab_axis) {
          // |c.x dx + t| < L with t = c.y dy + c.z dz in [tl, th].
          double tyl, tyh;
          scaled_range(c.y(), yl, yh, tyl, tyh);
          const double tl = tyl + tzl, th = tyh + tzh;
          if (std::fabs(c.x()) > 1e-6) {
            double a = (-L - th) / c.x(), b = (L - tl) / c.x();
            if (a > b) std::swap(a, b);
            xl = std::max(xl, a - margin), xh = std::min(xh, b + margin);
          } else if (!(tl < L + R * 1e-6 && th > -L - R * 1e-6)) {
            continue;
          }
          if (xl > xh) continue;
        }
        uint32_t begin, end;
        grid.row_range(y, z, cell_of(0, q.x() + xl), cell_of(0, q.x() + xh), begin, end);
        if (begin < end) scan.run(begin, end, out);
      }
    }
  }
  // NaN padding: every comparison on a padded lane is false.
  reserve_points(out, out.padded());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t k = out.count; k < out.padded(); ++k)
    out.dx[k] = out.dy[k] = out.dz[k] = nan, out.index[k] = -1;
}

}  // namespace dome::detect
