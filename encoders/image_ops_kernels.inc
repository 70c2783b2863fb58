// Body of image_ops::dilate_scale (contract in image_ops.hpp), written once
// with a small vector layer over the widest registers of the ISA it is
// compiled for (__m512 with AVX-512, __m256 with AVX2, SSE2's __m128 on
// baseline x86-64) and included once per ISA inside its own namespace
// (image_ops_kernels.cpp, _avx2.cpp, _avx512.cpp). Every lane does the same
// IEEE operations as the scalar definition: the dilation is a max of nine
// exact values (order-free), the scaling separate multiplies and adds (the
// including file turns off fused multiply-add contraction), so every path
// gives the same bits as cv::normalize + convertTo. Rows are processed whole
// with full vectors; the last vector of a row overlaps the previous one
// (outputs are computed from inputs, so recomputing a lane writes the same
// value), which avoids scalar tails. Nothing from the standard library is
// used (an inline std function instantiated with AVX-512 flags could be
// picked by the linker for baseline code). The including file includes
// <immintrin.h> first.

namespace {

#if defined(__AVX512F__)
typedef __m512 vf;
constexpr int kLanes = 16;
inline vf vload(const float* p) { return _mm512_loadu_ps(p); }
inline void vstore(float* p, vf v) { _mm512_storeu_ps(p, v); }
inline void vstream(float* p, vf v) { _mm512_stream_ps(p, v); }
inline vf vset(float x) { return _mm512_set1_ps(x); }
inline vf vmax(vf a, vf b) { return _mm512_max_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm512_min_ps(a, b); }
inline vf vadd(vf a, vf b) { return _mm512_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm512_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm512_mul_ps(a, b); }
inline float hmax(vf v) { return _mm512_reduce_max_ps(v); }
inline float hmin(vf v) { return _mm512_reduce_min_ps(v); }
#elif defined(__AVX2__)
typedef __m256 vf;
constexpr int kLanes = 8;
inline vf vload(const float* p) { return _mm256_loadu_ps(p); }
inline void vstore(float* p, vf v) { _mm256_storeu_ps(p, v); }
inline void vstream(float* p, vf v) { _mm256_stream_ps(p, v); }
inline vf vset(float x) { return _mm256_set1_ps(x); }
inline vf vmax(vf a, vf b) { return _mm256_max_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm256_min_ps(a, b); }
inline vf vadd(vf a, vf b) { return _mm256_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm256_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm256_mul_ps(a, b); }
inline float hmax(vf v) {
  alignas(32) float t[8];
  _mm256_store_ps(t, v);
  float m = t[0];
  for (int i = 1; i < 8; ++i) m = t[i] > m ? t[i] : m;
  return m;
}
inline float hmin(vf v) {
  alignas(32) float t[8];
  _mm256_store_ps(t, v);
  float m = t[0];
  for (int i = 1; i < 8; ++i) m = t[i] < m ? t[i] : m;
  return m;
}
#else
typedef __m128 vf;
constexpr int kLanes = 4;
inline vf vload(const float* p) { return _mm_loadu_ps(p); }
inline void vstore(float* p, vf v) { _mm_storeu_ps(p, v); }
inline void vstream(float* p, vf v) { _mm_stream_ps(p, v); }
inline vf vset(float x) { return _mm_set1_ps(x); }
inline vf vmax(vf a, vf b) { return _mm_max_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm_min_ps(a, b); }
inline vf vadd(vf a, vf b) { return _mm_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm_mul_ps(a, b); }
inline float hmax(vf v) {
  alignas(16) float t[4];
  _mm_store_ps(t, v);
  float m = t[0];
  for (int i = 1; i < 4; ++i) m = t[i] > m ? t[i] : m;
  return m;
}
inline float hmin(vf v) {
  alignas(16) float t[4];
  _mm_store_ps(t, v);
  float m = t[0];
  for (int i = 1; i < 4; ++i) m = t[i] < m ? t[i] : m;
  return m;
}
#endif

inline float max_f(float a, float b) { return a > b ? a : b; }
inline float min_f(float a, float b) { return a < b ? a : b; }
inline int min_i(int a, int b) { return a < b ? a : b; }
inline int max_i(int a, int b) { return a > b ? a : b; }

constexpr float kMagic = 8388608.f;  // 2^23

// round half to even((v * a + b) * 255), saturated to 0..255: adding and
// subtracting 2^23 rounds to an integer in the default rounding mode (as
// cvRound), exact for |x| < 2^22. max(r, 0) returns its second operand on
// equal zeros, so -0 becomes +0 as in the scalar form.
inline float scale_one(float v, float a, float b) {
  const float x = (v * a + b) * 255.f;
  float r = (x + kMagic) - kMagic;
  r = r > 0.f ? r : 0.f;
  return r < 255.f ? r : 255.f;
}

struct Scaler {
  vf a, b, k255, magic, zero;
  float fa, fb;
  Scaler(float fa_, float fb_)
      : a(vset(fa_)),
        b(vset(fb_)),
        k255(vset(255.f)),
        magic(vset(kMagic)),
        zero(vset(0.f)),
        fa(fa_),
        fb(fb_) {}
  vf operator()(vf v) const {
    const vf x = vmul(vadd(vmul(v, a), b), k255);
    const vf r = vsub(vadd(x, magic), magic);
    return vmin(vmax(r, zero), k255);
  }
};

inline void zero_floats(float* v, int n) {
  const vf z = vset(0.f);
  int j = 0;
  for (; j + kLanes <= n; j += kLanes) vstore(v + j, z);
  for (; j < n; ++j) v[j] = 0.f;
}

// Max of the padded rows a, m, c at columns j..j+2.
inline float max9(const float* a, const float* m, const float* c, int j) {
  const float c0 = max_f(a[j], max_f(m[j], c[j]));
  const float c1 = max_f(a[j + 1], max_f(m[j + 1], c[j + 1]));
  const float c2 = max_f(a[j + 2], max_f(m[j + 2], c[j + 2]));
  return max_f(c0, max_f(c1, c2));
}
inline vf vmax9(const float* a, const float* m, const float* c, int j) {
  const vf c0 = vmax(vload(a + j), vmax(vload(m + j), vload(c + j)));
  const vf c1 = vmax(vload(a + j + 1), vmax(vload(m + j + 1), vload(c + j + 1)));
  const vf c2 = vmax(vload(a + j + 2), vmax(vload(m + j + 2), vload(c + j + 2)));
  return vmax(c0, vmax(c1, c2));
}

// One dilated row (n pixels) from the padded rows a, m, c (n + 2 floats),
// scaled when `s` is given; else stored as is and folded into the running
// min/max.
#if defined(__AVX512F__)
// Column maxima of 16 padded columns at a time (masked loads stop at the
// row's end), the two shifted copies by lane rotation: three loads per 16
// pixels (Zen 4 splits unaligned 64-byte loads, so nine would be the limit).
inline __mmask16 first_lanes(int n) {
  return n >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << n) - 1);
}
inline vf col3(const float* a, const float* m, const float* c, int j, __mmask16 k) {
  return vmax(_mm512_maskz_loadu_ps(k, a + j),
              vmax(_mm512_maskz_loadu_ps(k, m + j), _mm512_maskz_loadu_ps(k, c + j)));
}
inline vf shifted(vf next, vf cur, int lanes) {
  const __m512i n = _mm512_castps_si512(next), c = _mm512_castps_si512(cur);
  return _mm512_castsi512_ps(lanes == 1 ? _mm512_alignr_epi32(n, c, 1)
                                        : _mm512_alignr_epi32(n, c, 2));
}
inline void dilated_row(const float* a, const float* m, const float* c, float* row, int n,
                        const Scaler* s, vf& lo, vf& hi, float&, float&) {
  const int w = n + 2;
  const Scaler sc = s ? *s : Scaler(0.f, 0.f);  // a local copy stays in registers
  vf cur = col3(a, m, c, 0, first_lanes(w));
  for (int j = 0; j < n; j += 16) {
    const vf next = j + 16 < w ? col3(a, m, c, j + 16, first_lanes(w - j - 16)) : vset(0.f);
    const vf d = vmax(cur, vmax(shifted(next, cur, 1), shifted(next, cur, 2)));
    const __mmask16 k = first_lanes(n - j);
    if (s) {
      _mm512_mask_storeu_ps(row + j, k, sc(d));
    } else {
      _mm512_mask_storeu_ps(row + j, k, d);
      lo = _mm512_mask_min_ps(lo, k, lo, d);
      hi = _mm512_mask_max_ps(hi, k, hi, d);
    }
    cur = next;
  }
}
#else
// Nine loads per vector (all from the input: a column-max buffer read back
// at offsets 1 and 2 would stall on store forwarding).
inline void dilated_row(const float* a, const float* m, const float* c, float* row, int n,
                        const Scaler* s, vf& lo, vf& hi, float& slo, float& shi) {
  if (n < kLanes) {
    for (int j = 0; j < n; ++j) {
      const float d = max9(a, m, c, j);
      if (s) {
        row[j] = scale_one(d, s->fa, s->fb);
      } else {
        row[j] = d;
        slo = min_f(slo, d);
        shi = max_f(shi, d);
      }
    }
    return;
  }
  const Scaler sc = s ? *s : Scaler(0.f, 0.f);  // a local copy stays in registers
  for (int j = 0;; j += kLanes) {
    if (j > n - kLanes) j = n - kLanes;  // last vector overlaps
    const vf d = vmax9(a, m, c, j);
    if (s) {
      vstore(row + j, sc(d));
    } else {
      vstore(row + j, d);
      lo = vmin(lo, d);
      hi = vmax(hi, d);
    }
    if (j == n - kLanes) break;
  }
}
#endif

// In place over n contiguous pixels (not idempotent: scalar tail).
inline void scale_span(float* v, int n, const Scaler& s) {
  int j = 0;
  for (; j + kLanes <= n; j += kLanes) vstore(v + j, s(vload(v + j)));
  for (; j < n; ++j) v[j] = scale_one(v[j], s.fa, s.fb);
}

// cv::normalize: scale and shift in double, applied in float.
inline Scaler scaler_for(float lo, float hi) {
  const double smin = lo, smax = hi;
  const double scale = (smax - smin) > 2.220446049250313e-16 ? 1.0 / (smax - smin) : 0.0;
  const double shift = -smin * scale;
  return Scaler(static_cast<float>(scale), static_cast<float>(shift));
}

// Planes written through an L1/L2-resident scratch and then to `out` with
// streaming stores, when every plane is 64-byte aligned and a whole number
// of vectors: the batch tensor is far larger than the caches and nothing
// reads it back here, so this saves each output line's read for ownership
// (the stores were the limit). Scratch capacity: three 64 x 64 planes.
constexpr int kScratchFloats = 3 * 4096;

inline bool streamable(float* const* out, int count, int pixels) {
  if (count > 3 || pixels % 16 != 0 || count * pixels > kScratchFloats) return false;
  for (int k = 0; k < count; ++k)
    if (reinterpret_cast<unsigned long>(out[k]) % 64 != 0) return false;
  return true;
}

void dilate_scale(const float* const* in, int count, int size, const Box& t, float* const* out,
                  float known_max) {
  const int p = size + 2, pixels = size * size;
  const Box b{max_i(0, t.r0 - 1), min_i(size - 1, t.r1 + 1), max_i(0, t.c0 - 1),
              min_i(size - 1, t.c1 + 1)};
  if (b.r0 > b.r1 || b.c0 > b.c1) {
    for (int k = 0; k < count; ++k) zero_floats(out[k], pixels);
    return;
  }
  const bool whole = b.r0 == 0 && b.c0 == 0 && b.r1 == size - 1 && b.c1 == size - 1;
  const bool stream = streamable(out, count, pixels);
  alignas(64) float scratch[kScratchFloats];
  float* dst[3];
  if (stream)
    for (int k = 0; k < count; ++k) dst[k] = scratch + k * pixels;
  // Whole rows of the grown box are computed: outside the touched box the
  // input is zero, so those pixels dilate to 0 and (the minimum being 0 unless
  // the box is the whole image) scale to +0, as the zeroed rest of the image.
  const bool fused = !whole && known_max >= 0;
  // The minimum is 0 (pixels outside the grown box), the maximum the largest
  // input value (dilation only copies values): scale while dilating.
  const Scaler fused_scale = scaler_for(0.f, known_max >= 0 ? known_max : 0.f);
  vf lo = vset(3.4028234663852886e38f), hi = vset(0.f);
  float slo = 3.4028234663852886e38f, shi = 0.f;
  for (int k = 0; k < count; ++k) {
    float* o = stream ? dst[k] : out[k];
    zero_floats(o, b.r0 * size);
    zero_floats(o + (b.r1 + 1) * size, (size - 1 - b.r1) * size);
    for (int r = b.r0; r <= b.r1; ++r) {
      // Padded rows r, r+1, r+2 = image rows r-1..r+1; padded column j+1 =
      // image column j.
      const float* a = in[k] + r * p;
      dilated_row(a, a + p, a + 2 * p, o + r * size, size, fused ? &fused_scale : nullptr, lo, hi,
                  slo, shi);
    }
  }
  float l = min_f(hmin(lo), slo), h = max_f(hmax(hi), shi);
  if (!whole) l = 0.f;  // pixels outside the box are 0
  const Scaler s = scaler_for(l, h);
  if (stream) {
    // Unscaled planes: scaling the zero rows too changes nothing (they only
    // exist when the minimum is 0, and scale to +0).
    for (int k = 0; k < count; ++k) {
      const float* src = dst[k];
      float* o = out[k];
      if (fused)
        for (int j = 0; j < pixels; j += kLanes) vstream(o + j, vload(src + j));
      else
        for (int j = 0; j < pixels; j += kLanes) vstream(o + j, s(vload(src + j)));
    }
    return;
  }
  if (fused) return;
  const int first = b.r0 * size, n = (b.r1 - b.r0 + 1) * size;
  for (int k = 0; k < count; ++k) scale_span(out[k] + first, n, s);
}

}  // namespace
