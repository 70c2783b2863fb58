#include "dome/encoders/image_ops.hpp"

#include <emmintrin.h>  // SSE2: baseline x86-64

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

namespace dome::image_ops {

void dilate3x3(const float* in, int size, float* out) {
  const int p = size + 2;
  // Column maxima of three padded rows; the caller's sizes are small (60).
  float colmax[4096 + 8];
  for (int r = 0; r < size; ++r) {
    const float* a = in + static_cast<size_t>(r) * p;
    const float* b = a + p;
    const float* c = b + p;
    int j = 0;
    for (; j + 4 <= p; j += 4)
      _mm_storeu_ps(colmax + j, _mm_max_ps(_mm_loadu_ps(a + j),
                                           _mm_max_ps(_mm_loadu_ps(b + j), _mm_loadu_ps(c + j))));
    for (; j < p; ++j) colmax[j] = std::max(a[j], std::max(b[j], c[j]));
    float* o = out + static_cast<size_t>(r) * size;
    j = 0;
    for (; j + 4 <= size; j += 4)
      _mm_storeu_ps(o + j,
                    _mm_max_ps(_mm_loadu_ps(colmax + j), _mm_max_ps(_mm_loadu_ps(colmax + j + 1),
                                                                    _mm_loadu_ps(colmax + j + 2))));
    for (; j < size; ++j) o[j] = std::max(colmax[j], std::max(colmax[j + 1], colmax[j + 2]));
  }
}

// v = round_half_even((v * a + b) * 255), clamped to 0..255.
static void minmax_scale_span(float* v, int pixels, float a, float b) {
  const __m128 va = _mm_set1_ps(a), vb = _mm_set1_ps(b), v255 = _mm_set1_ps(255.f);
  const __m128 zero = _mm_setzero_ps();
  int i = 0;
  for (; i + 4 <= pixels; i += 4) {
    // Normalized value in float, then x255 and round to nearest even
    // (cvtps2dq under the default rounding mode, as OpenCV's cvRound).
    __m128 x = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(v + i), va), vb), v255);
    __m128 r = _mm_cvtepi32_ps(_mm_cvtps_epi32(x));
    _mm_storeu_ps(v + i, _mm_min_ps(_mm_max_ps(r, zero), v255));
  }
  for (; i < pixels; ++i) {
    const float x = (v[i] * a + b) * 255.f;
    v[i] = std::min(255.f, std::max(0.f, static_cast<float>(std::nearbyint(x))));
  }
}

void minmax_to_255(float* const* planes, int count, int pixels) {
  float lo = FLT_MAX, hi = -FLT_MAX;
  for (int c = 0; c < count; ++c) {
    const float* v = planes[c];
    __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi);
    int i = 0;
    for (; i + 4 <= pixels; i += 4) {
      const __m128 x = _mm_loadu_ps(v + i);
      vlo = _mm_min_ps(vlo, x);
      vhi = _mm_max_ps(vhi, x);
    }
    alignas(16) float l[4], h[4];
    _mm_store_ps(l, vlo);
    _mm_store_ps(h, vhi);
    for (int k = 0; k < 4; ++k) {
      lo = std::min(lo, l[k]);
      hi = std::max(hi, h[k]);
    }
    for (; i < pixels; ++i) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
  }
  // cv::normalize: scale and shift in double, applied in float.
  const double smin = lo, smax = hi;
  const double scale = (smax - smin) > DBL_EPSILON ? 1.0 / (smax - smin) : 0.0;
  const double shift = -smin * scale;
  const float a = static_cast<float>(scale), b = static_cast<float>(shift);
  for (int c = 0; c < count; ++c) minmax_scale_span(planes[c], pixels, a, b);
}

}  // namespace dome::image_ops

namespace dome::image_ops {

void dilate_scale(const float* const* in, int count, int size, const Box& t, float* const* out,
                  float known_max) {
  const int pixels = size * size, p = size + 2;
  const Box b{std::max(0, t.r0 - 1), std::min(size - 1, t.r1 + 1), std::max(0, t.c0 - 1),
              std::min(size - 1, t.c1 + 1)};
  const bool whole = b.r0 == 0 && b.c0 == 0 && b.r1 == size - 1 && b.c1 == size - 1;
  if (!whole && known_max >= 0 && b.r0 <= b.r1 && b.c0 <= b.c1) {
    // One pass: the minimum is 0 (pixels outside the grown box), the maximum
    // is the largest input value (dilation only copies values).
    const double scale = known_max > DBL_EPSILON ? 1.0 / known_max : 0.0;
    const float fa = static_cast<float>(scale), fb = static_cast<float>(-0.0 * scale);
    const __m128 va = _mm_set1_ps(fa), vb = _mm_set1_ps(fb), v255 = _mm_set1_ps(255.f);
    const __m128 zero = _mm_setzero_ps();
    const int width = b.c1 - b.c0 + 1;
    float colmax[4096 + 8];
    for (int k = 0; k < count; ++k) {
      float* o = out[k];
      std::memset(o, 0, sizeof(float) * static_cast<size_t>(b.r0) * size);
      std::memset(o + static_cast<size_t>(b.r1 + 1) * size, 0,
                  sizeof(float) * static_cast<size_t>(size - 1 - b.r1) * size);
      for (int r = b.r0; r <= b.r1; ++r) {
        const float* a = in[k] + static_cast<size_t>(r) * p + b.c0;
        const float* m = a + p;
        const float* c = m + p;
        int j = 0;
        for (; j + 4 <= width + 2; j += 4)
          _mm_storeu_ps(colmax + j,
                        _mm_max_ps(_mm_loadu_ps(a + j),
                                   _mm_max_ps(_mm_loadu_ps(m + j), _mm_loadu_ps(c + j))));
        for (; j < width + 2; ++j) colmax[j] = std::max(a[j], std::max(m[j], c[j]));
        float* row = o + static_cast<size_t>(r) * size;
        std::fill(row, row + b.c0, 0.f);
        std::fill(row + b.c1 + 1, row + size, 0.f);
        row += b.c0;
        j = 0;
        for (; j + 4 <= width; j += 4) {
          const __m128 v =
              _mm_max_ps(_mm_loadu_ps(colmax + j),
                         _mm_max_ps(_mm_loadu_ps(colmax + j + 1), _mm_loadu_ps(colmax + j + 2)));
          const __m128 x = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(v, va), vb), v255);
          const __m128 q = _mm_cvtepi32_ps(_mm_cvtps_epi32(x));
          _mm_storeu_ps(row + j, _mm_min_ps(_mm_max_ps(q, zero), v255));
        }
        for (; j < width; ++j) {
          const float v = std::max(colmax[j], std::max(colmax[j + 1], colmax[j + 2]));
          const float x = (v * fa + fb) * 255.f;
          row[j] = std::min(255.f, std::max(0.f, static_cast<float>(std::nearbyint(x))));
        }
      }
    }
    return;
  }
  float lo = FLT_MAX, hi = -FLT_MAX;
  float colmax[4096 + 8];
  for (int k = 0; k < count; ++k) {
    float* o = out[k];
    if (!whole) std::memset(o, 0, sizeof(float) * pixels);
    if (b.r0 > b.r1 || b.c0 > b.c1) continue;
    __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi);
    const int width = b.c1 - b.c0 + 1;
    for (int r = b.r0; r <= b.r1; ++r) {
      // Padded rows r, r+1, r+2 = image rows r-1..r+1; padded column j+1 = image column j.
      const float* a = in[k] + static_cast<size_t>(r) * p + b.c0;
      const float* m = a + p;
      const float* c = m + p;
      int j = 0;
      for (; j + 4 <= width + 2; j += 4)
        _mm_storeu_ps(colmax + j, _mm_max_ps(_mm_loadu_ps(a + j),
                                             _mm_max_ps(_mm_loadu_ps(m + j), _mm_loadu_ps(c + j))));
      for (; j < width + 2; ++j) colmax[j] = std::max(a[j], std::max(m[j], c[j]));
      float* row = o + static_cast<size_t>(r) * size + b.c0;
      j = 0;
      for (; j + 4 <= width; j += 4) {
        const __m128 v =
            _mm_max_ps(_mm_loadu_ps(colmax + j),
                       _mm_max_ps(_mm_loadu_ps(colmax + j + 1), _mm_loadu_ps(colmax + j + 2)));
        _mm_storeu_ps(row + j, v);
        vlo = _mm_min_ps(vlo, v);
        vhi = _mm_max_ps(vhi, v);
      }
      for (; j < width; ++j) {
        const float v = std::max(colmax[j], std::max(colmax[j + 1], colmax[j + 2]));
        row[j] = v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    alignas(16) float l[4], h[4];
    _mm_store_ps(l, vlo);
    _mm_store_ps(h, vhi);
    for (int q = 0; q < 4; ++q) {
      lo = std::min(lo, l[q]);
      hi = std::max(hi, h[q]);
    }
  }
  if (b.r0 > b.r1 || b.c0 > b.c1) return;
  if (!whole) lo = std::min(lo, 0.f);  // pixels outside the box are 0
  const double smin = lo, smax = hi;
  const double scale = (smax - smin) > DBL_EPSILON ? 1.0 / (smax - smin) : 0.0;
  const double shift = -smin * scale;
  const float fa = static_cast<float>(scale), fb = static_cast<float>(shift);
  const int width = b.c1 - b.c0 + 1;
  for (int k = 0; k < count; ++k) {
    if (whole) {
      minmax_scale_span(out[k], pixels, fa, fb);
      continue;
    }
    for (int r = b.r0; r <= b.r1; ++r)
      minmax_scale_span(out[k] + static_cast<size_t>(r) * size + b.c0, width, fa, fb);
  }
}

}  // namespace dome::image_ops
