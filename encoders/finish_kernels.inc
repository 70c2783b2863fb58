// Body of the finish kernels (contract in finish_kernels.hpp), included once
// per ISA inside its own namespace (finish_kernels.cpp, _avx2.cpp,
// _avx512.cpp). Nothing from the standard library is used: an inline std
// function instantiated with AVX-512 flags could be picked by the linker for
// baseline code. The including file turns off fused multiply-add contraction.

namespace {

inline double abs_d(double x) { return x < 0 ? -x : x; }
inline float max_f(float a, float b) { return a > b ? a : b; }

// a[w[0]], a[w[1]], ...: scalar loads and inserts, which were faster than
// vgatherdps on the AMD (Zen 5) cores measured: 1.0 against 1.7-3.4 ns a
// cell with AVX-512, 1.4 against 2.5 with AVX2.
#if defined(__AVX512F__)
inline __m256 load8(const float* a, const uint32_t* w) {
  return _mm256_setr_ps(a[w[0]], a[w[1]], a[w[2]], a[w[3]], a[w[4]], a[w[5]], a[w[6]], a[w[7]]);
}
#elif defined(__AVX2__)
inline __m128 load4(const float* a, const uint32_t* w) {
  return _mm_setr_ps(a[w[0]], a[w[1]], a[w[2]], a[w[3]]);
}
#endif

float normal_values(const uint32_t* win, int n, const float* nx, const float* ny, const float* nz,
                    const double R[3][3], float* m0, float* m1, float* m2) {
  float top = 0.f;
  int t = 0;
#if defined(__AVX512F__)
  // Eight lanes of doubles; the normals loaded as floats.
  __m512d r[3][3];
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) r[k][j] = _mm512_set1_pd(R[k][j]);
  __m256 vtop = _mm256_setzero_ps();
  float* m[3] = {m0, m1, m2};
  for (; t + 8 <= n; t += 8) {
    const __m512d x = _mm512_cvtps_pd(load8(nx, win + t));
    const __m512d y = _mm512_cvtps_pd(load8(ny, win + t));
    const __m512d z = _mm512_cvtps_pd(load8(nz, win + t));
    for (int k = 0; k < 3; ++k) {
      const __m512d d =
          _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(r[k][0], x), _mm512_mul_pd(r[k][1], y)),
                        _mm512_mul_pd(r[k][2], z));
      const __m256 v = _mm512_cvtpd_ps(_mm512_abs_pd(d));
      _mm256_storeu_ps(m[k] + t, v);
      vtop = _mm256_max_ps(vtop, v);
    }
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, vtop);
  for (int i = 0; i < 8; ++i) top = max_f(top, lanes[i]);
#elif defined(__AVX2__)
  __m256d r[3][3];
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) r[k][j] = _mm256_set1_pd(R[k][j]);
  const __m256d sign = _mm256_set1_pd(-0.0);
  __m128 vtop = _mm_setzero_ps();
  float* m[3] = {m0, m1, m2};
  for (; t + 4 <= n; t += 4) {
    const __m256d x = _mm256_cvtps_pd(load4(nx, win + t));
    const __m256d y = _mm256_cvtps_pd(load4(ny, win + t));
    const __m256d z = _mm256_cvtps_pd(load4(nz, win + t));
    for (int k = 0; k < 3; ++k) {
      const __m256d d =
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(r[k][0], x), _mm256_mul_pd(r[k][1], y)),
                        _mm256_mul_pd(r[k][2], z));
      const __m128 v = _mm256_cvtpd_ps(_mm256_andnot_pd(sign, d));
      _mm_storeu_ps(m[k] + t, v);
      vtop = _mm_max_ps(vtop, v);
    }
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, vtop);
  for (int i = 0; i < 4; ++i) top = max_f(top, lanes[i]);
#endif
  for (; t < n; ++t) {
    const uint32_t i = win[t];
    const double x = nx[i], y = ny[i], z = nz[i];
    const float a = static_cast<float>(abs_d(R[0][0] * x + R[0][1] * y + R[0][2] * z));
    const float b = static_cast<float>(abs_d(R[1][0] * x + R[1][1] * y + R[1][2] * z));
    const float c = static_cast<float>(abs_d(R[2][0] * x + R[2][1] * y + R[2][2] * z));
    m0[t] = a;
    m1[t] = b;
    m2[t] = c;
    top = max_f(top, max_f(a, max_f(b, c)));
  }
  return top;
}

float height_values(const double* hsum, const uint32_t* count, int n, float* out) {
  float top = 0.f;
  int t = 0;
#if defined(__AVX512F__)
  __m256 vtop = _mm256_setzero_ps();
  const __m256 one = _mm256_set1_ps(1.f);
  for (; t + 8 <= n; t += 8) {
    const __m512d c =
        _mm512_cvtepu32_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(count + t)));
    const __m256 h =
        _mm256_sub_ps(one, _mm512_cvtpd_ps(_mm512_div_pd(_mm512_loadu_pd(hsum + t), c)));
    _mm256_storeu_ps(out + t, h);
    vtop = _mm256_max_ps(vtop, h);
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, vtop);
  for (int i = 0; i < 8; ++i) top = max_f(top, lanes[i]);
#elif defined(__AVX2__)
  __m128 vtop = _mm_setzero_ps();
  const __m128 one = _mm_set1_ps(1.f);
  for (; t + 4 <= n; t += 4) {
    // Counts below 2^31 (a cloud's weights): the signed conversion is exact.
    const __m256d c =
        _mm256_cvtepi32_pd(_mm_loadu_si128(reinterpret_cast<const __m128i*>(count + t)));
    const __m128 h = _mm_sub_ps(one, _mm256_cvtpd_ps(_mm256_div_pd(_mm256_loadu_pd(hsum + t), c)));
    _mm_storeu_ps(out + t, h);
    vtop = _mm_max_ps(vtop, h);
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, vtop);
  for (int i = 0; i < 4; ++i) top = max_f(top, lanes[i]);
#endif
  for (; t < n; ++t) {
    const float h = 1.f - static_cast<float>(hsum[t] / count[t]);
    out[t] = h;
    top = max_f(top, h);
  }
  return top;
}

// Plain loops: the compiler vectorizes the reductions.
void box_of(const int32_t* __restrict pos, int n, int bits, int box[4]) {
  const int low = (1 << bits) - 1;
  int r0 = 1 << 30, r1 = -1, c0 = 1 << 30, c1 = -1;
  for (int t = 0; t < n; ++t) {
    const int r = pos[t] >> bits, c = pos[t] & low;
    r0 = r < r0 ? r : r0;
    r1 = r > r1 ? r : r1;
    c0 = c < c0 ? c : c0;
    c1 = c > c1 ? c : c1;
  }
  box[0] = r0 - 1;
  box[1] = r1 - 1;
  box[2] = c0 - 1;
  box[3] = c1 - 1;
}

}  // namespace

const FinishKernels& kernels() {
  static const FinishKernels k{&normal_values, &height_values, &box_of};
  return k;
}
