#include "dome/detect/hand_search.hpp"

#include <emmintrin.h>

#include <cmath>
#include <limits>

namespace dome::detect {

float float_above(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

float float_below(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

namespace {

inline __m128 in_span(__m128 v, FloatSpan s) {
  return _mm_and_ps(_mm_cmpgt_ps(v, _mm_set1_ps(s.lo)), _mm_cmplt_ps(v, _mm_set1_ps(s.hi)));
}

inline float hmin(__m128 v) {
  v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(v);
}

inline float hmax(__m128 v) {
  v = _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(v);
}

}  // namespace

float to_hand_frame(const LocalPoints& pts, const Eigen::Matrix3f& R, float hand_height, float* x,
                    float* y) {
  const __m128 a0 = _mm_set1_ps(R(0, 0)), a1 = _mm_set1_ps(R(1, 0)), a2 = _mm_set1_ps(R(2, 0));
  const __m128 b0 = _mm_set1_ps(R(0, 1)), b1 = _mm_set1_ps(R(1, 1)), b2 = _mm_set1_ps(R(2, 1));
  const __m128 c0 = _mm_set1_ps(R(0, 2)), c1 = _mm_set1_ps(R(1, 2)), c2 = _mm_set1_ps(R(2, 2));
  const __m128 hh = _mm_set1_ps(hand_height), nhh = _mm_set1_ps(-hand_height);
  const __m128 nan = _mm_set1_ps(std::numeric_limits<float>::quiet_NaN());
  __m128 mn = _mm_set1_ps(std::numeric_limits<float>::infinity());
  const size_t n = pts.padded();
  const float *DX = pts.dx.data(), *DY = pts.dy.data(), *DZ = pts.dz.data();
  for (size_t i = 0; i < n; i += 4) {
    const __m128 dx = _mm_loadu_ps(DX + i), dy = _mm_loadu_ps(DY + i), dz = _mm_loadu_ps(DZ + i);
    // Eigen's Vector3f dot order: v0 w0 + (v1 w1 + v2 w2).
    const __m128 px =
        _mm_add_ps(_mm_mul_ps(a0, dx), _mm_add_ps(_mm_mul_ps(a1, dy), _mm_mul_ps(a2, dz)));
    const __m128 py =
        _mm_add_ps(_mm_mul_ps(b0, dx), _mm_add_ps(_mm_mul_ps(b1, dy), _mm_mul_ps(b2, dz)));
    const __m128 pz =
        _mm_add_ps(_mm_mul_ps(c0, dx), _mm_add_ps(_mm_mul_ps(c1, dy), _mm_mul_ps(c2, dz)));
    const __m128 in = _mm_and_ps(_mm_cmpgt_ps(pz, nhh), _mm_cmplt_ps(pz, hh));
    const __m128 xm = _mm_or_ps(_mm_and_ps(in, px), _mm_andnot_ps(in, nan));
    _mm_storeu_ps(x + i, xm);
    _mm_storeu_ps(y + i, py);
    mn = _mm_min_ps(xm, mn);  // NaN lanes keep mn
  }
  return hmin(mn);
}

size_t lateral_below(const float* x, const float* y, size_t padded, float x_limit,
                     std::vector<float>& out) {
  if (out.size() < padded + 4) out.resize(padded + 4);
  float* o = out.data();
  size_t n = 0;
  const __m128 lim = _mm_set1_ps(x_limit);
  for (size_t i = 0; i < padded; i += 4) {
    int m = _mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(x + i), lim));
    while (m) {
      const int j = __builtin_ctz(static_cast<unsigned>(m));
      m &= m - 1;
      o[n++] = y[i + static_cast<size_t>(j)];
    }
  }
  const size_t p = (n + 3) / 4 * 4;
  for (size_t k = n; k < p; ++k) o[k] = std::numeric_limits<float>::quiet_NaN();
  return n;
}

bool any_in_spans(const float* v, size_t n, FloatSpan a, FloatSpan b) {
  for (size_t i = 0; i < n; i += 4) {
    const __m128 y = _mm_loadu_ps(v + i);
    if (_mm_movemask_ps(_mm_or_ps(in_span(y, a), in_span(y, b)))) return true;
  }
  return false;
}

float min_x_in_spans(const float* x, const float* y, size_t padded, FloatSpan a, FloatSpan b) {
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  __m128 mn = inf;
  for (size_t i = 0; i < padded; i += 4) {
    const __m128 py = _mm_loadu_ps(y + i), px = _mm_loadu_ps(x + i);
    const __m128 m = _mm_or_ps(in_span(py, a), in_span(py, b));
    mn = _mm_min_ps(_mm_or_ps(_mm_and_ps(m, px), _mm_andnot_ps(m, inf)), mn);
  }
  return hmin(mn);
}

void points_in_box(const float* x, const float* y, size_t padded, FloatSpan xs, FloatSpan ys,
                   std::vector<int>& inside, float& lo, float& hi) {
  inside.clear();
  __m128 vlo = _mm_set1_ps(std::numeric_limits<float>::max());
  __m128 vhi = _mm_set1_ps(-std::numeric_limits<float>::max());
  for (size_t i = 0; i < padded; i += 4) {
    const __m128 px = _mm_loadu_ps(x + i), py = _mm_loadu_ps(y + i);
    const __m128 m = _mm_and_ps(in_span(px, xs), in_span(py, ys));
    int bits = _mm_movemask_ps(m);
    if (!bits) continue;
    vlo = _mm_min_ps(_mm_or_ps(_mm_and_ps(m, py), _mm_andnot_ps(m, vlo)), vlo);
    vhi = _mm_max_ps(_mm_or_ps(_mm_and_ps(m, py), _mm_andnot_ps(m, vhi)), vhi);
    while (bits) {
      const int j = __builtin_ctz(static_cast<unsigned>(bits));
      bits &= bits - 1;
      inside.push_back(static_cast<int>(i) + j);
    }
  }
  lo = hmin(vlo);
  hi = hmax(vhi);
}

}  // namespace dome::detect
