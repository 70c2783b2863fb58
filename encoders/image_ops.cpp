#include "dome/encoders/image_ops.hpp"

#include <emmintrin.h>  // SSE2: baseline x86-64

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

namespace dome::image_ops {

void store_fence() { _mm_sfence(); }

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

void dilate_scale(const float* const* in, int count, int size, const Box& touched,
                  float* const* out, float known_max) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.dilate_scale(in, count, size, touched, out, known_max);
}

bool u8_applies(int size, const Box& t) {
  if (size > kMaxU8Size || t.r0 > t.r1 || t.c0 > t.c1) return false;
  // The grown box must leave a pixel of the image out.
  return t.r0 > 1 || t.c0 > 1 || t.r1 < size - 2 || t.c1 < size - 2;
}

bool has_untouched_neighbourhood(const int32_t* pos, int n, int size) {
  // One 64-bit mask of touched columns per row, dilated with shifts and ORs.
  uint64_t rows[kMaxU8Size + 2] = {};
  for (int t = 0; t < n; ++t) rows[pos[t] >> 6] |= uint64_t{1} << (pos[t] & 63);
  const uint64_t image = ((uint64_t{1} << size) - 1) << 1;  // padded columns 1..size
  for (int r = 1; r <= size; ++r) {
    const uint64_t m = rows[r - 1] | rows[r] | rows[r + 1];
    if (((m | m << 1 | m >> 1) & image) != image) return true;
  }
  return false;
}

bool has_zero_neighbourhood(const float* plane, int size) {
  static const ImageKernels& k = image_kernels(active_isa());
  return k.has_zero_neighbourhood(plane, size);
}

void means_scale_u8(const float* mean, int size, const Box& t, float top, float known_max,
                    uint8_t* plane, uint8_t* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.means_scale_u8(mean, size, t, top, known_max, plane, out);
}

void dilate_scale_u8(float* in, int size, const Box& touched, float known_max, uint8_t* plane,
                     uint8_t* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.dilate_scale_u8(in, size, touched, known_max, plane, out);
}

void u8_to_float(const uint8_t* in, int n, float* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.u8_to_float(in, n, out);
}

void median3_u8(const uint8_t* a, const uint8_t* b, const uint8_t* c, int n, uint8_t* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.median3_u8(a, b, c, n, out);
}

void scale_pack(const float* const* v, const float* top, int count, int n, uint32_t* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.scale_pack(v, top, count, n, out);
}

void dilate_packed(uint32_t* plane, int size, const Box& touched, uint32_t* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.dilate_packed(plane, size, touched, out);
}

void unpack_to_float(const uint32_t* in, int n, int count, float* const* out) {
  static const ImageKernels& k = image_kernels(active_isa());
  k.unpack_to_float(in, n, count, out);
}

const ImageKernels& image_kernels(Isa isa) {
  switch (isa) {
    case Isa::Avx512:
      return avx512_kernels::kernels();
    case Isa::Avx2:
      return avx2_kernels::kernels();
    case Isa::Scalar:
      break;
  }
  return scalar_kernels::kernels();
}

}  // namespace dome::image_ops
