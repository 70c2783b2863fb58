#include "dome/detect/local_points.hpp"

#include <emmintrin.h>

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

void gather_local(const GridIndex& grid, const Eigen::Vector3f& sample, float radius,
                  const Eigen::Vector3f* slab_axis, float slab_limit, LocalPoints& out) {
  out.count = 0;
  const float* X = grid.sorted_x();
  const float* Y = grid.sorted_y();
  const float* Z = grid.sorted_z();
  const int* orig = grid.original().data();
  const float r2 = radius * radius;
  const float qx = sample.x(), qy = sample.y(), qz = sample.z();
  // Without a slab, an axis of zero and an infinite limit accept everything.
  const Eigen::Vector3f c = slab_axis ? *slab_axis : Eigen::Vector3f::Zero();
  const float lim = slab_axis ? slab_limit : std::numeric_limits<float>::infinity();
  const __m128 vqx = _mm_set1_ps(qx), vqy = _mm_set1_ps(qy), vqz = _mm_set1_ps(qz);
  const __m128 vr2 = _mm_set1_ps(r2), vlim = _mm_set1_ps(lim);
  const __m128 c0 = _mm_set1_ps(c.x()), c1 = _mm_set1_ps(c.y()), c2 = _mm_set1_ps(c.z());
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const Eigen::Vector3f ext = Eigen::Vector3f::Constant(radius);
  grid.for_each_range(sample - ext, sample + ext, [&](uint32_t begin, uint32_t end) {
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
  });
  // NaN padding: every comparison on a padded lane is false.
  reserve_points(out, out.padded());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t k = out.count; k < out.padded(); ++k)
    out.dx[k] = out.dy[k] = out.dz[k] = nan, out.index[k] = -1;
}

}  // namespace dome::detect
