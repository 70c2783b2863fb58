// Bodies of the 8-bit image kernels (contract in image_ops.hpp), included once
// per ISA after image_ops_kernels.inc (whose float vector layer and Scaler
// they use) inside the ISA's own namespace. The 8-bit vector layer below is
// the widest integer register of the ISA: 64 bytes with AVX-512 (BW), 32 with
// AVX2, 16 with SSE2. Stores of whole vectors may write up to one vector past
// the row they belong to; the callers' buffers have that slack and the rows
// are written in increasing order, so a spill is overwritten by its own row.

namespace {

#if defined(__AVX512F__)
typedef __m512i vb;
constexpr int kBytes = 64;
inline vb bload(const uint8_t* p) { return _mm512_loadu_si512(p); }
inline void bstore(uint8_t* p, vb v) { _mm512_storeu_si512(p, v); }
inline vb bmax(vb a, vb b) { return _mm512_max_epu8(a, b); }
inline vb bmin(vb a, vb b) { return _mm512_min_epu8(a, b); }
inline vb bzero() { return _mm512_setzero_si512(); }
// 16 bytes -> 16 floats.
inline vf widen(const uint8_t* p) {
  return _mm512_cvtepi32_ps(
      _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
}
// 16 floats holding integers 0..255 -> 16 bytes.
inline void narrow(vf v, uint8_t* p) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm512_cvtepi32_epi8(_mm512_cvttps_epi32(v)));
}
#elif defined(__AVX2__)
typedef __m256i vb;
constexpr int kBytes = 32;
inline vb bload(const uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
inline void bstore(uint8_t* p, vb v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
inline vb bmax(vb a, vb b) { return _mm256_max_epu8(a, b); }
inline vb bmin(vb a, vb b) { return _mm256_min_epu8(a, b); }
inline vb bzero() { return _mm256_setzero_si256(); }
inline vf widen(const uint8_t* p) {
  return _mm256_cvtepi32_ps(
      _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
}
inline void narrow(vf v, uint8_t* p) {
  const __m256i i = _mm256_cvttps_epi32(v);
  const __m128i w = _mm_packs_epi32(_mm256_castsi256_si128(i), _mm256_extracti128_si256(i, 1));
  _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_packus_epi16(w, w));
}
#else
typedef __m128i vb;
constexpr int kBytes = 16;
inline vb bload(const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
inline void bstore(uint8_t* p, vb v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
inline vb bmax(vb a, vb b) { return _mm_max_epu8(a, b); }
inline vb bmin(vb a, vb b) { return _mm_min_epu8(a, b); }
inline vb bzero() { return _mm_setzero_si128(); }
inline vf widen(const uint8_t* p) {
  int32_t w;
  __builtin_memcpy(&w, p, 4);
  const __m128i z = _mm_setzero_si128();
  return _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(w), z), z));
}
inline void narrow(vf v, uint8_t* p) {
  const __m128i i = _mm_cvttps_epi32(v);
  const __m128i w = _mm_packs_epi32(i, i);
  const int32_t b = _mm_cvtsi128_si32(_mm_packus_epi16(w, w));
  __builtin_memcpy(p, &b, 4);
}
#endif

inline void zero_bytes(uint8_t* p, int n) {
  for (int j = 0; j < n; j += kBytes) bstore(p + j, bzero());  // may spill: see above
}

// Scales padded float columns [j0, j0 + n) of one row to bytes (the same
// Scaler as dilate_scale, so the same values) and clears those floats.
inline void scale_row_to_u8(float* in, int j0, int n, const Scaler& s, uint8_t* out) {
  if (n < kLanes) {
    for (int j = j0; j < j0 + n; ++j) {
      out[j] = static_cast<uint8_t>(scale_one(in[j], s.fa, s.fb));
      in[j] = 0.f;
    }
    return;
  }
  const int last = j0 + n - kLanes;
  for (int j = j0;; j += kLanes) {
    if (j > last) j = last;  // the last vector overlaps: the same bytes again
    narrow(s(vload(in + j)), out + j);
    if (j == last) break;
  }
  for (int j = j0;; j += kLanes) {
    if (j > last) j = last;
    vstore(in + j, vset(0.f));
    if (j == last) break;
  }
}

void dilate_bytes(uint8_t* plane, int size, const Box& t, uint8_t* out) {
  const int g0 = max_i(0, t.r0 - 1), g1 = min_i(size - 1, t.r1 + 1);
  // Rows before the grown box, then its rows in order (a row's spill is
  // overwritten by the next one), then the rest (which also clears the last
  // spill): the zero rows dilate to 0. The loads of whole vectors reach past
  // a row's 64 bytes into the next row only in lanes past the image columns.
  zero_bytes(out, g0 * size);
  for (int r = g0; r <= g1; ++r) {
    const uint8_t* a = plane + r * 64;
    for (int j = 0; j < size; j += kBytes) {
      const vb c0 = bmax(bload(a + j), bmax(bload(a + 64 + j), bload(a + 128 + j)));
      const vb c1 = bmax(bload(a + j + 1), bmax(bload(a + 65 + j), bload(a + 129 + j)));
      const vb c2 = bmax(bload(a + j + 2), bmax(bload(a + 66 + j), bload(a + 130 + j)));
      bstore(out + r * size + j, bmax(c0, bmax(c1, c2)));
    }
  }
  for (int j = (g1 + 1) * size; j < size * size; ++j) out[j] = 0;
  for (int r = t.r0; r <= t.r1; ++r) zero_bytes(plane + (r + 1) * 64, 64);
}

void dilate_scale_u8(float* in, int size, const Box& t, float known_max, uint8_t* plane,
                     uint8_t* out) {
  const int p = size + 2;
  // The minimum is 0 (pixels outside the grown box), the maximum known.
  const Scaler s = scaler_for(0.f, known_max);
  for (int r = t.r0; r <= t.r1; ++r)
    scale_row_to_u8(in + (r + 1) * p, t.c0 + 1, t.c1 - t.c0 + 1, s, plane + (r + 1) * 64);
  dilate_bytes(plane, size, t, out);
}

void scale_to_u8(const float* v, int n, float known_max, uint8_t* out) {
  const Scaler s = scaler_for(0.f, known_max);
  int j = 0;
  for (; j + kLanes <= n; j += kLanes) narrow(s(vload(v + j)), out + j);
  for (; j < n; ++j) out[j] = static_cast<uint8_t>(scale_one(v[j], s.fa, s.fb));
}

void u8_to_float(const uint8_t* in, int n, float* out) {
  int j = 0;
  if (n % kLanes == 0 && reinterpret_cast<unsigned long>(out) % 64 == 0) {
    for (; j < n; j += kLanes) vstream(out + j, widen(in + j));
    _mm_sfence();  // streaming stores are weakly ordered
    return;
  }
  for (; j + kLanes <= n; j += kLanes) vstore(out + j, widen(in + j));
  for (; j < n; ++j) out[j] = static_cast<float>(in[j]);
}

void median3_u8(const uint8_t* a, const uint8_t* b, const uint8_t* c, int n, uint8_t* out) {
  int j = 0;
  for (; j + kBytes <= n; j += kBytes) {
    const vb x = bload(a + j), y = bload(b + j), z = bload(c + j);
    bstore(out + j, bmax(bmin(x, y), bmin(bmax(x, y), z)));
  }
  for (; j < n; ++j) {
    const uint8_t x = a[j], y = b[j], z = c[j];
    const uint8_t lo = x < y ? x : y, hi = x < y ? y : x;
    const uint8_t m = hi < z ? hi : z;
    out[j] = lo > m ? lo : m;
  }
}

}  // namespace

const ImageKernels& kernels() {
  static const ImageKernels k{&dilate_scale, &dilate_scale_u8, &dilate_bytes,
                              &scale_to_u8,  &u8_to_float,     &median3_u8};
  return k;
}
