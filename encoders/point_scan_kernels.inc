// Body of the point-scan kernel (contract in point_scan_kernels.hpp), written
// once over a small vector layer: __m512 and 16-bit lane masks with AVX-512,
// __m256 with AVX2, SSE2's __m128 on baseline x86-64; included once per ISA
// inside its own namespace (point_scan_kernels*.cpp, which include
// <immintrin.h> first and turn off fused multiply-add contraction). Every
// lane does the float operations of the encoder's original SSE2 loop, in the
// same order, so the events are the same on every ISA. Nothing from the
// standard library is used (an inline std function instantiated with
// AVX-512 flags could be picked by the linker for baseline code).

namespace {

#if defined(__AVX512F__)
typedef __m512 vf;
typedef __m512i vi;
typedef __mmask16 vm;
constexpr int kLanes = 16;
inline vf vset(float x) { return _mm512_set1_ps(x); }
inline vf vload(const float* p) { return _mm512_loadu_ps(p); }
inline vf vload_n(const float* p, int n) {
  return _mm512_maskz_loadu_ps(static_cast<__mmask16>((1u << n) - 1), p);
}
inline void vstore(float* p, vf v) { _mm512_storeu_ps(p, v); }
inline void istore(int32_t* p, vi v) { _mm512_storeu_si512(p, v); }
inline vf vadd(vf a, vf b) { return _mm512_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm512_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm512_mul_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm512_min_ps(a, b); }
inline vf vabs(vf a) {
  return _mm512_castsi512_ps(
      _mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7fffffff)));
}
inline vm lt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
inline vm gt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
inline vm m_and(vm a, vm b) { return static_cast<vm>(a & b); }
inline vm m_or(vm a, vm b) { return static_cast<vm>(a | b); }
inline vm m_none() { return 0; }
inline unsigned bits(vm m) { return m; }
inline vi cvtt(vf a) { return _mm512_cvttps_epi32(a); }
inline vf cvt(vi a) { return _mm512_cvtepi32_ps(a); }
#elif defined(__AVX2__)
typedef __m256 vf;
typedef __m256i vi;
typedef __m256 vm;
constexpr int kLanes = 8;
inline vf vset(float x) { return _mm256_set1_ps(x); }
inline vf vload(const float* p) { return _mm256_loadu_ps(p); }
inline vf vload_n(const float* p, int n) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_maskload_ps(p, _mm256_cmpgt_epi32(_mm256_set1_epi32(n), lane));
}
inline void vstore(float* p, vf v) { _mm256_storeu_ps(p, v); }
inline void istore(int32_t* p, vi v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
inline vf vadd(vf a, vf b) { return _mm256_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm256_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm256_mul_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm256_min_ps(a, b); }
inline vf vabs(vf a) {
  return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
}
inline vm lt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
inline vm gt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
inline vm m_and(vm a, vm b) { return _mm256_and_ps(a, b); }
inline vm m_or(vm a, vm b) { return _mm256_or_ps(a, b); }
inline vm m_none() { return _mm256_setzero_ps(); }
inline unsigned bits(vm m) { return static_cast<unsigned>(_mm256_movemask_ps(m)); }
inline vi cvtt(vf a) { return _mm256_cvttps_epi32(a); }
inline vf cvt(vi a) { return _mm256_cvtepi32_ps(a); }
#else
typedef __m128 vf;
typedef __m128i vi;
typedef __m128 vm;
constexpr int kLanes = 4;
inline vf vset(float x) { return _mm_set1_ps(x); }
inline vf vload(const float* p) { return _mm_loadu_ps(p); }
inline vf vload_n(const float* p, int n) {
  alignas(16) float t[4] = {0.f, 0.f, 0.f, 0.f};
  for (int j = 0; j < n; ++j) t[j] = p[j];
  return _mm_load_ps(t);
}
inline void vstore(float* p, vf v) { _mm_storeu_ps(p, v); }
inline void istore(int32_t* p, vi v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
inline vf vadd(vf a, vf b) { return _mm_add_ps(a, b); }
inline vf vsub(vf a, vf b) { return _mm_sub_ps(a, b); }
inline vf vmul(vf a, vf b) { return _mm_mul_ps(a, b); }
inline vf vmin(vf a, vf b) { return _mm_min_ps(a, b); }
inline vf vabs(vf a) { return _mm_and_ps(a, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))); }
inline vm lt(vf a, vf b) { return _mm_cmplt_ps(a, b); }
inline vm gt(vf a, vf b) { return _mm_cmpgt_ps(a, b); }
inline vm m_and(vm a, vm b) { return _mm_and_ps(a, b); }
inline vm m_or(vm a, vm b) { return _mm_or_ps(a, b); }
inline vm m_none() { return _mm_setzero_ps(); }
inline unsigned bits(vm m) { return static_cast<unsigned>(_mm_movemask_ps(m)); }
inline vi cvtt(vf a) { return _mm_cvttps_epi32(a); }
inline vf cvt(vi a) { return _mm_cvtepi32_ps(a); }
#endif

// Bits set in a 16-bit mask (the POPCNT instruction where the build enables
// it, AVX2 / AVX-512; no libgcc call on baseline x86-64).
inline unsigned pop16(unsigned x) {
#if defined(__POPCNT__)
  return static_cast<unsigned>(__builtin_popcount(x));
#endif
  x = x - ((x >> 1) & 0x5555u);
  x = (x & 0x3333u) + ((x >> 2) & 0x3333u);
  x = (x + (x >> 4)) & 0x0f0fu;
  return (x + (x >> 8)) & 0x1fu;
}

inline int lowest(unsigned m) { return __builtin_ctz(m); }

// The height value's axis of projection p: u2, u0, u1 (docs/encoders.md).
constexpr int kValueAxis[3] = {2, 0, 1};

#if defined(__AVX512F__)
// The Fast events of one vector (lanes `k`), by compression into whole-vector
// stores at `n`.
inline void emit_fast(const ScanSetup& s, const ScanEvents& out, int n, __mmask16 k, uint32_t i,
                      vf d2, const vi cells[3], const vf hv[3]) {
  // The points of a vector are contiguous: masked loads, no gathers.
  const vi lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const vi idx = _mm512_maskz_compress_epi32(k, _mm512_add_epi32(lane, _mm512_set1_epi32(i)));
  _mm512_storeu_si512(out.index + n, idx);
  const vi w = _mm512_maskz_compress_epi32(k, _mm512_maskz_loadu_epi32(k, s.weight + i));
  const vi ii = _mm512_maskz_compress_epi32(k, _mm512_maskz_loadu_epi32(k, s.input_index + i));
  _mm512_storeu_si512(out.weight + n, w);
  const vi db = _mm512_maskz_compress_epi32(k, _mm512_castps_si512(d2));
  const vi keybit = _mm512_set1_epi64(static_cast<long long>(kScanKeyBit));
  for (int h = 0; h < 2; ++h) {
    const __m256i ih = h ? _mm512_extracti64x4_epi64(ii, 1) : _mm512_castsi512_si256(ii);
    const __m256i dh = h ? _mm512_extracti64x4_epi64(db, 1) : _mm512_castsi512_si256(db);
    _mm512_storeu_si512(out.key + n + 8 * h,
                        _mm512_or_si512(_mm512_or_si512(_mm512_cvtepu32_epi64(ih), keybit),
                                        _mm512_slli_epi64(_mm512_cvtepu32_epi64(dh), 32)));
  }
  const vi sm1 = _mm512_set1_epi32(s.size - 1), vs = _mm512_set1_epi32(s.size);
  const vi c0 = _mm512_min_epi32(_mm512_maskz_compress_epi32(k, cells[0]), sm1);
  const vi c1 = _mm512_min_epi32(_mm512_maskz_compress_epi32(k, cells[1]), sm1);
  _mm512_storeu_si512(out.cell[0] + n,
                      _mm512_add_epi32(_mm512_mullo_epi32(_mm512_sub_epi32(sm1, c0), vs), c1));
  if (s.projections == 3) {
    const vi c2 = _mm512_min_epi32(_mm512_maskz_compress_epi32(k, cells[2]), sm1);
    const vi r2 = _mm512_mullo_epi32(_mm512_sub_epi32(sm1, c2), vs);
    _mm512_storeu_si512(out.cell[1] + n, _mm512_add_epi32(r2, c1));
    _mm512_storeu_si512(out.cell[2] + n, _mm512_add_epi32(r2, c0));
  }
  if (s.heights) {
    const __m512d wd[2] = {_mm512_cvtepu32_pd(_mm512_castsi512_si256(w)),
                           _mm512_cvtepu32_pd(_mm512_extracti64x4_epi64(w, 1))};
    for (int p = 0; p < s.projections; ++p) {
      const int a = kValueAxis[p];
      const vf hc = _mm512_maskz_compress_ps(k, hv[a]);
      const __m512d iu = _mm512_set1_pd(s.iu[a]);
      const __m512d lo = _mm512_cvtps_pd(_mm512_castps512_ps256(hc));
      const __m512d hi = _mm512_cvtps_pd(
          _mm256_castsi256_ps(_mm512_extracti64x4_epi64(_mm512_castps_si512(hc), 1)));
      _mm512_storeu_pd(out.height[p] + n, _mm512_mul_pd(wd[0], _mm512_mul_pd(lo, iu)));
      _mm512_storeu_pd(out.height[p] + n + 8, _mm512_mul_pd(wd[1], _mm512_mul_pd(hi, iu)));
    }
  }
}

inline void emit_index(uint32_t* out, __mmask16 k, uint32_t i) {
  const vi lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  _mm512_storeu_si512(out,
                      _mm512_maskz_compress_epi32(k, _mm512_add_epi32(lane, _mm512_set1_epi32(i))));
}
#endif

ScanCounts scan(const ScanSetup& s, const ScanRange* ranges, int nranges, ScanEvents out) {
  vf r[3][3], blo[3], bhi[3], flo[3], fhi[3], fclo[3], fchi[3], fk[3];
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) r[k][j] = vset(s.R[k][j]);
    blo[k] = vset(s.blo[k]);
    bhi[k] = vset(s.bhi[k]);
    flo[k] = vset(s.lo[k]);
    fhi[k] = vset(s.hi[k]);
    fclo[k] = vset(s.clo[k]);
    fchi[k] = vset(s.chi[k]);
    fk[k] = vset(s.k[k]);
  }
  const vf sx = vset(s.s[0]), sy = vset(s.s[1]), sz = vset(s.s[2]), r2 = vset(s.r2);
  const vf fm = vset(1e-6f), ffm = vset(2e-4f), ffm1 = vset(1.f - 2e-4f), zero = vset(0.f);
  const int axes = s.projections == 3 ? 3 : 2;
  int nf = 0, ne = 0, nn = 0;
  uint64_t close = 0;
  for (int q = 0; q < nranges; ++q) {
    const uint32_t begin = ranges[q].begin, end = ranges[q].end;
    for (uint32_t i = begin; i < end; i += kLanes) {
      const int lanes =
          end - i < static_cast<uint32_t>(kLanes) ? static_cast<int>(end - i) : kLanes;
      const unsigned valid = (1u << lanes) - 1;
      vf px, py, pz;
      if (lanes == kLanes) {
        px = vload(s.x + i);
        py = vload(s.y + i);
        pz = vload(s.z + i);
      } else {
        px = vload_n(s.x + i, lanes);
        py = vload_n(s.y + i, lanes);
        pz = vload_n(s.z + i, lanes);
      }
      const vf dx = vsub(px, sx), dy = vsub(py, sy), dz = vsub(pz, sz);
      const vf d2 = vadd(vadd(vmul(dx, dx), vmul(dy, dy)), vmul(dz, dz));
      const unsigned mr = bits(lt(d2, r2)) & valid;
      if (!mr) continue;
      if (s.neighbours) {
#if defined(__AVX512F__)
        emit_index(out.neighbour + nn, static_cast<__mmask16>(mr), i);
        nn += static_cast<int>(pop16(mr));
#else
        for (unsigned m = mr; m; m &= m - 1) out.neighbour[nn++] = i + lowest(m);
#endif
      }
      // The box, face and border tests as minima of differences, one compare
      // each (for finite floats without flush-to-zero, x - y > 0 exactly when
      // x > y, and min(x, y) > 0 exactly when both are): a few vector
      // operations instead of some thirty compares and mask operations.
      vf hv[3];
      for (int k = 0; k < 3; ++k)
        hv[k] = vadd(vadd(vmul(r[k][0], dx), vmul(r[k][1], dy)), vmul(r[k][2], dz));
      vf box = vmin(vsub(hv[0], blo[0]), vsub(bhi[0], hv[0]));
      for (int k = 1; k < 3; ++k) box = vmin(box, vmin(vsub(hv[k], blo[k]), vsub(bhi[k], hv[k])));
      const unsigned mb = bits(gt(box, zero)) & mr;
      if (!mb) continue;
      // Faces and cell borders decided in float where rounding cannot matter;
      // the other lanes take the exact path.
      vf face = vset(1.f), in = face, cl = face, border = face;
      vi cells[3] = {cvtt(zero), cvtt(zero), cvtt(zero)};
      for (int k = 0; k < 3; ++k) {
        const vf a = vsub(hv[k], flo[k]), b = vsub(fhi[k], hv[k]);
        const vf ca = vsub(hv[k], fclo[k]), cb = vsub(fchi[k], hv[k]);
        face = vmin(face, vmin(vmin(vabs(a), vabs(b)), vmin(vabs(ca), vabs(cb))));
        in = vmin(in, vmin(a, b));
        cl = vmin(cl, vmin(ca, cb));
        if (k < axes) {
          const vf f = vmul(a, fk[k]);
          cells[k] = cvtt(f);
          const vf fr = vsub(f, cvt(cells[k]));
          // fr < 2e-4 or fr > 1 - 2e-4
          border = vmin(border, vmin(vsub(fr, ffm), vsub(ffm1, fr)));
        }
        hv[k] = a;  // the height values of Fast events
      }
      const unsigned m_in = bits(gt(in, zero));
      const unsigned near = bits(lt(face, fm)) | (m_in & bits(lt(border, zero)));
      const unsigned closing_box = bits(gt(cl, zero));
      const unsigned m_near = near & mb;
      const unsigned m_inside = m_in & mb & ~m_near;
      close += pop16(closing_box & mb & ~m_near);
#if defined(__AVX512F__)
      if (m_near) {
        const __mmask16 k = static_cast<__mmask16>(m_near);
        emit_index(out.exact + ne, k, i);
        _mm512_storeu_ps(out.exact_d2 + ne, _mm512_maskz_compress_ps(k, d2));
        ne += static_cast<int>(pop16(m_near));
      }
      if (m_inside) {
        emit_fast(s, out, nf, static_cast<__mmask16>(m_inside), i, d2, cells, hv);
        nf += static_cast<int>(pop16(m_inside));
      }
#else
      if (!(m_near | m_inside)) continue;
      alignas(64) float d2s[kLanes], hs[3][kLanes];
      alignas(64) int32_t cs[3][kLanes];
      vstore(d2s, d2);
      for (int k = 0; k < 3; ++k) {
        vstore(hs[k], hv[k]);
        if (k < axes) istore(cs[k], cells[k]);
      }
      for (unsigned m = m_near; m; m &= m - 1) {
        const int l = lowest(m);
        out.exact[ne] = i + l;
        out.exact_d2[ne] = d2s[l];
        ++ne;
      }
      const int S = s.size;
      for (unsigned m = m_inside; m; m &= m - 1) {
        const int l = lowest(m);
        const uint32_t j = i + l;
        const uint32_t w = s.weight[j];
        uint32_t db;
        __builtin_memcpy(&db, &d2s[l], sizeof db);
        out.index[nf] = j;
        out.weight[nf] = w;
        out.key[nf] = kScanKeyBit | static_cast<uint64_t>(db) << 32 | s.input_index[j];
        int32_t c[3] = {0, 0, 0};
        for (int k = 0; k < axes; ++k) c[k] = cs[k][l] < S - 1 ? cs[k][l] : S - 1;
        out.cell[0][nf] = (S - 1 - c[0]) * S + c[1];
        if (s.projections == 3) {
          out.cell[1][nf] = (S - 1 - c[2]) * S + c[1];
          out.cell[2][nf] = (S - 1 - c[2]) * S + c[0];
        }
        if (s.heights)
          for (int p = 0; p < s.projections; ++p) {
            const int a = kValueAxis[p];
            out.height[p][nf] = static_cast<double>(w) * (static_cast<double>(hs[a][l]) * s.iu[a]);
          }
        ++nf;
      }
#endif
    }
  }
  ScanCounts res;
  res.fast = nf;
  res.exact = ne;
  res.neighbours = nn;
  res.closing = close;
  return res;
}

}  // namespace

const PointScanKernels& kernels() {
  static const PointScanKernels k{&scan};
  return k;
}
