// Body of image_ops::dilate_scale (contract in image_ops.hpp) as plain loops
// the compiler vectorizes; included once per ISA inside its own namespace
// (image_ops_kernels.cpp, _avx2.cpp, _avx512.cpp). Nothing from the standard
// library is used (an inline std function instantiated with AVX-512 flags
// could be picked by the linker for baseline code), and the including file
// turns off fused multiply-add contraction, so every path gives the same bits
// as cv::normalize + convertTo.

namespace {

inline float max_f(float a, float b) { return a > b ? a : b; }
inline int min_i(int a, int b) { return a < b ? a : b; }
inline int max_i(int a, int b) { return a > b ? a : b; }

// Non-negative floats order like their bit patterns: integer reductions,
// which vectorize (float ones would need -ffast-math).
typedef int32_t __attribute__((may_alias)) float_bits;

inline void range_non_negative(const float* v, int n, int32_t& lo, int32_t& hi) {
  const float_bits* __restrict b = reinterpret_cast<const float_bits*>(v);
  int32_t l = lo, h = hi;
  for (int x = 0; x < n; ++x) {
    l = b[x] < l ? b[x] : l;
    h = b[x] > h ? b[x] : h;
  }
  lo = l;
  hi = h;
}

inline float bits_to_float(int32_t b) {
  float f;
  __builtin_memcpy(&f, &b, sizeof f);
  return f;
}

// colmax[j] = max of the three rows at j, j < n.
inline void column_max(const float* __restrict a, const float* __restrict m,
                       const float* __restrict c, float* __restrict colmax, int n) {
  for (int j = 0; j < n; ++j) colmax[j] = max_f(a[j], max_f(m[j], c[j]));
}

// row[j] = max of colmax[j..j+2].
inline void row_max(const float* __restrict colmax, float* __restrict row, int n) {
  for (int j = 0; j < n; ++j) row[j] = max_f(colmax[j], max_f(colmax[j + 1], colmax[j + 2]));
}

// v = round half to even((v * a + b) * 255), saturated to 0..255: adding
// and subtracting 2^23 rounds to an integer in the default rounding mode
// (as cvRound), exact for |x| < 2^22.
inline void scale_row(float* __restrict v, int n, float a, float b) {
  const float magic = 8388608.f;
  for (int j = 0; j < n; ++j) {
    const float x = (v[j] * a + b) * 255.f;
    float r = (x + magic) - magic;
    r = r > 0.f ? r : 0.f;
    v[j] = r < 255.f ? r : 255.f;
  }
}

inline void zero(float* __restrict v, int n) {
  for (int j = 0; j < n; ++j) v[j] = 0.f;
}

void dilate_scale(const float* const* in, int count, int size, const Box& t, float* const* out,
                  float known_max) {
  const int p = size + 2;
  const Box b{max_i(0, t.r0 - 1), min_i(size - 1, t.r1 + 1), max_i(0, t.c0 - 1),
              min_i(size - 1, t.c1 + 1)};
  const bool empty = b.r0 > b.r1 || b.c0 > b.c1;
  const bool whole = b.r0 == 0 && b.c0 == 0 && b.r1 == size - 1 && b.c1 == size - 1;
  const int width = b.c1 - b.c0 + 1;
  float colmax[4096 + 8];
  // Dilate the grown box (padded rows r, r+1, r+2 = image rows r-1..r+1,
  // padded column j+1 = image column j), zero the rest.
  for (int k = 0; k < count; ++k) {
    float* o = out[k];
    if (empty) {
      zero(o, size * size);
      continue;
    }
    zero(o, b.r0 * size);
    zero(o + (b.r1 + 1) * size, (size - 1 - b.r1) * size);
    for (int r = b.r0; r <= b.r1; ++r) {
      const float* a = in[k] + r * p + b.c0;
      column_max(a, a + p, a + 2 * p, colmax, width + 2);
      float* row = o + r * size;
      zero(row, b.c0);
      zero(row + b.c1 + 1, size - 1 - b.c1);
      row_max(colmax, row + b.c0, width);
    }
  }
  if (empty) return;
  float lo, hi;
  if (!whole && known_max >= 0) {
    // The minimum is 0 (pixels outside the grown box), the maximum the
    // largest input value (dilation only copies values).
    lo = 0.f;
    hi = known_max;
  } else {
    int32_t l = 0x7f7fffff, h = 0;
    for (int k = 0; k < count; ++k)
      for (int r = b.r0; r <= b.r1; ++r) range_non_negative(out[k] + r * size + b.c0, width, l, h);
    lo = bits_to_float(l);
    hi = bits_to_float(h);
    if (!whole) lo = 0.f;  // pixels outside the box are 0
  }
  // cv::normalize: scale and shift in double, applied in float.
  const double smin = lo, smax = hi;
  const double scale = (smax - smin) > 2.220446049250313e-16 ? 1.0 / (smax - smin) : 0.0;
  const double shift = -smin * scale;
  const float fa = static_cast<float>(scale), fb = static_cast<float>(shift);
  for (int k = 0; k < count; ++k)
    for (int r = b.r0; r <= b.r1; ++r) scale_row(out[k] + r * size + b.c0, width, fa, fb);
}

}  // namespace

const ImageKernels& kernels() {
  static const ImageKernels k{&dilate_scale};
  return k;
}
