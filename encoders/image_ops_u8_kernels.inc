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
// Bit i set where lane i is not 0.
inline unsigned nonzero_bits(vf v) {
  return _mm512_cmp_ps_mask(v, _mm512_setzero_ps(), _CMP_NEQ_UQ);
}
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
inline unsigned nonzero_bits(vf v) {
  return static_cast<unsigned>(
      _mm256_movemask_ps(_mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_NEQ_UQ)));
}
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
inline unsigned nonzero_bits(vf v) {
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmpneq_ps(v, _mm_setzero_ps())));
}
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

// Four 8-bit channels packed in one 32-bit pixel (channel k in byte k).
#if defined(__AVX512F__)
typedef __m512i vi;
inline vi to_int(vf v) { return _mm512_cvttps_epi32(v); }
inline vi ior_shifted(vi acc, vi v, int k) {
  return _mm512_or_si512(acc, _mm512_sll_epi32(v, _mm_cvtsi32_si128(8 * k)));
}
inline vi izero() { return _mm512_setzero_si512(); }
inline void istore(uint32_t* p, vi v) { _mm512_storeu_si512(p, v); }
inline vi iload(const uint32_t* p) { return _mm512_loadu_si512(p); }
// Byte k of each pixel moved to its lane's low byte, the others zeroed.
template <int K>
inline vf channel_of(vi v) {
  // Shuffles stay within 16-byte lanes: pixel i of a lane reads byte 4i + K.
  const vi pick = _mm512_broadcast_i32x4(
      _mm_setr_epi32(static_cast<int>(0x80808000u | K), static_cast<int>(0x80808004u | K),
                     static_cast<int>(0x80808008u | K), static_cast<int>(0x8080800cu | K)));
  return _mm512_cvtepi32_ps(_mm512_shuffle_epi8(v, pick));
}
#elif defined(__AVX2__)
typedef __m256i vi;
inline vi to_int(vf v) { return _mm256_cvttps_epi32(v); }
inline vi ior_shifted(vi acc, vi v, int k) {
  return _mm256_or_si256(acc, _mm256_sll_epi32(v, _mm_cvtsi32_si128(8 * k)));
}
inline vi izero() { return _mm256_setzero_si256(); }
inline void istore(uint32_t* p, vi v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
inline vi iload(const uint32_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
template <int K>
inline vf channel_of(vi v) {
  // Shuffles stay within 16-byte lanes: pixel i of a lane reads byte 4i + K.
  const vi pick = _mm256_broadcastsi128_si256(
      _mm_setr_epi32(static_cast<int>(0x80808000u | K), static_cast<int>(0x80808004u | K),
                     static_cast<int>(0x80808008u | K), static_cast<int>(0x8080800cu | K)));
  return _mm256_cvtepi32_ps(_mm256_shuffle_epi8(v, pick));
}
#else
typedef __m128i vi;
inline vi to_int(vf v) { return _mm_cvttps_epi32(v); }
inline vi ior_shifted(vi acc, vi v, int k) {
  return _mm_or_si128(acc, _mm_sll_epi32(v, _mm_cvtsi32_si128(8 * k)));
}
inline vi izero() { return _mm_setzero_si128(); }
inline void istore(uint32_t* p, vi v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
inline vi iload(const uint32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
template <int K>
inline vf channel_of(vi v) {
  return _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(v, 8 * K), _mm_set1_epi32(255)));
}
#endif

// Whole vectors (may spill: see above). The empty asm keeps the loop as it
// is: the compiler would call memset, which costs more than a short row.
inline void zero_bytes(uint8_t* p, int n) {
  for (int j = 0; j < n; j += kBytes) {
    bstore(p + j, bzero());
    __asm__("" : : "r"(p) : "memory");
  }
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
  // Column blocks of one vector, each run down the rows: per padded row the
  // max of three neighbours once, then the max of three such rows (the
  // 3x3 max). With several blocks the last overlaps the one before (the
  // same bytes again), so no store spills into a row already written; a
  // single block's spill goes into the next row, written after it.
  const int last = size > kBytes ? size - kBytes : 0;
  for (int j = 0;; j += kBytes) {
    if (j > last) j = last;
    auto across = [&](int padded_row) {
      const uint8_t* a = plane + padded_row * 64 + j;
      return bmax(bload(a), bmax(bload(a + 1), bload(a + 2)));
    };
    vb above = across(g0), here = across(g0 + 1);
    for (int r = g0; r <= g1; ++r) {
      const vb below = across(r + 2);
      bstore(out + r * size + j, bmax(above, bmax(here, below)));
      above = here;
      here = below;
    }
    if (j == last) break;
  }
  zero_bytes(out + (g1 + 1) * size, (size - 1 - g1) * size);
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

void means_scale_u8(const float* mean, int size, const Box& t, float top, float known_max,
                    uint8_t* plane, uint8_t* out) {
  // As dilate_scale_u8 on the plane max(top - mean, 0), made row by row
  // from the means (an empty cell's +inf gives 0) without the float plane.
  const Scaler s = scaler_for(0.f, known_max);
  const int n = t.c1 - t.c0 + 1;
  const vf vtop = vset(top), zero = vset(0.f);
  for (int r = t.r0; r <= t.r1; ++r) {
    const float* m = mean + (r - t.r0) * size;
    uint8_t* dst = plane + (r + 1) * 64 + t.c0 + 1;
    if (n < kLanes) {
      for (int j = 0; j < n; ++j) {
        const float v = top - m[j];
        dst[j] = static_cast<uint8_t>(scale_one(v > 0.f ? v : 0.f, s.fa, s.fb));
      }
      continue;
    }
    const int last = n - kLanes;
    for (int j = 0;; j += kLanes) {
      if (j > last) j = last;  // the last vector overlaps: the same bytes again
      narrow(s(vmax(vsub(vtop, vload(m + j)), zero)), dst + j);
      if (j == last) break;
    }
  }
  dilate_bytes(plane, size, t, out);
}

void scale_pack(const float* const* v, const float* top, int count, int n, uint32_t* out) {
  Scaler s[4] = {scaler_for(0.f, 0.f), scaler_for(0.f, 0.f), scaler_for(0.f, 0.f),
                 scaler_for(0.f, 0.f)};
  for (int k = 0; k < count; ++k) s[k] = scaler_for(0.f, top[k]);
  int j = 0;
  for (; j + kLanes <= n; j += kLanes) {
    vi acc = izero();
    for (int k = 0; k < count; ++k) acc = ior_shifted(acc, to_int(s[k](vload(v[k] + j))), k);
    istore(out + j, acc);
  }
  for (; j < n; ++j) {
    uint32_t acc = 0;
    for (int k = 0; k < count; ++k)
      acc |= static_cast<uint32_t>(scale_one(v[k][j], s[k].fa, s[k].fb)) << (8 * k);
    out[j] = acc;
  }
}

void dilate_packed(uint32_t* plane, int size, const Box& t, uint32_t* out) {
  const int g0 = max_i(0, t.r0 - 1), g1 = min_i(size - 1, t.r1 + 1);
  constexpr int kPx = kBytes / 4;  // pixels per vector
  // As dilate_bytes, on 32-bit pixels (each byte dilated on its own): rows
  // of 64 pixels; whole vectors may spill past a row, overwritten later.
  zero_bytes(reinterpret_cast<uint8_t*>(out), g0 * size * 4);
  // As dilate_bytes: column blocks down the rows, the last block
  // overlapping.
  const int last = size > kPx ? size - kPx : 0;
  for (int j = 0;; j += kPx) {
    if (j > last) j = last;
    auto across = [&](int padded_row) {
      const uint8_t* a = reinterpret_cast<const uint8_t*>(plane + padded_row * 64 + j);
      return bmax(bload(a), bmax(bload(a + 4), bload(a + 8)));
    };
    vb above = across(g0), here = across(g0 + 1);
    for (int r = g0; r <= g1; ++r) {
      const vb below = across(r + 2);
      bstore(reinterpret_cast<uint8_t*>(out + r * size + j), bmax(above, bmax(here, below)));
      above = here;
      here = below;
    }
    if (j == last) break;
  }
  zero_bytes(reinterpret_cast<uint8_t*>(out + (g1 + 1) * size), (size - 1 - g1) * size * 4);
  for (int r = t.r0; r <= t.r1; ++r)
    zero_bytes(reinterpret_cast<uint8_t*>(plane + (r + 1) * 64), 256);
}

template <int C>
inline void unpack_vector(vi v, float* const* out, int j, bool stream) {
  const vf c[4] = {channel_of<0>(v), C > 1 ? channel_of<1>(v) : vset(0.f),
                   C > 2 ? channel_of<2>(v) : vset(0.f), C > 3 ? channel_of<3>(v) : vset(0.f)};
  for (int k = 0; k < C; ++k) stream ? vstream(out[k] + j, c[k]) : vstore(out[k] + j, c[k]);
}

template <int C>
void unpack_channels(const uint32_t* in, int n, float* const* out) {
  bool stream = n % kLanes == 0;
  for (int k = 0; k < C; ++k) stream &= reinterpret_cast<unsigned long>(out[k]) % 64 == 0;
  int j = 0;
  if (stream) {
    for (; j < n; j += kLanes) unpack_vector<C>(iload(in + j), out, j, true);
    return;
  }
  for (; j + kLanes <= n; j += kLanes) unpack_vector<C>(iload(in + j), out, j, false);
  for (; j < n; ++j)
    for (int k = 0; k < C; ++k) out[k][j] = static_cast<float>((in[j] >> (8 * k)) & 255u);
}

void unpack_to_float(const uint32_t* in, int n, int count, float* const* out) {
  switch (count) {
    case 1:
      return unpack_channels<1>(in, n, out);
    case 2:
      return unpack_channels<2>(in, n, out);
    case 3:
      return unpack_channels<3>(in, n, out);
    default:
      return unpack_channels<4>(in, n, out);
  }
}

void u8_to_float(const uint8_t* in, int n, float* out) {
  int j = 0;
  if (n % kLanes == 0 && reinterpret_cast<unsigned long>(out) % 64 == 0) {
    for (; j < n; j += kLanes) vstream(out + j, widen(in + j));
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

bool has_zero_neighbourhood(const float* in, int size) {
  const int p = size + 2;
  // One 64-bit mask of the non-zero pixels per padded row (pixel x at bit x
  // + 1; the padding is 0), dilated with shifts and ORs. Whole vectors read
  // up to kLanes - 1 floats past a row's last pixel (at most into the
  // padding row below the image when size > kLanes); those bits are masked.
  uint64_t rows[kMaxU8Size + 2] = {};
  const uint64_t image = ((uint64_t{1} << size) - 1) << 1;
  for (int r = 1; r <= size; ++r) {
    const float* row = in + r * p + 1;
    uint64_t bits = 0;
    int j = 0;
    if (size > kLanes)
      for (; j < size; j += kLanes) bits |= uint64_t{nonzero_bits(vload(row + j))} << j;
    for (; j < size; ++j) bits |= uint64_t{row[j] != 0.f} << j;
    rows[r] = (bits << 1) & image;
  }
  for (int r = 1; r <= size; ++r) {
    const uint64_t m = rows[r - 1] | rows[r] | rows[r + 1];
    if (((m | m << 1 | m >> 1) & image) != image) return true;
  }
  return false;
}

}  // namespace

const ImageKernels& kernels() {
  static const ImageKernels k{
      &dilate_scale,  &dilate_scale_u8, &u8_to_float,     &median3_u8,
      &scale_pack,    &dilate_packed,   &unpack_to_float, &has_zero_neighbourhood,
      &means_scale_u8};
  return k;
}
