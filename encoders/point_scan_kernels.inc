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

// Bits set in a 16-bit mask (no libgcc call on baseline x86-64).
inline unsigned pop16(unsigned x) {
  x = x - ((x >> 1) & 0x5555u);
  x = (x & 0x3333u) + ((x >> 2) & 0x3333u);
  x = (x + (x >> 4)) & 0x0f0fu;
  return (x + (x >> 8)) & 0x1fu;
}

inline int lowest(unsigned m) { return __builtin_ctz(m); }

int scan(const ScanSetup& s, const ScanRange* ranges, int nranges, ScanEvents out,
         uint64_t& closing) {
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
  const int axes = s.cell_axes;
  int n = 0;
  uint64_t close = 0;
  for (int q = 0; q < nranges; ++q) {
    const uint32_t begin = ranges[q].begin, end = ranges[q].end, tail = ranges[q].tail;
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
      vf hv[3];
      vm in_b = lt(d2, r2);
      for (int k = 0; k < 3; ++k) {
        hv[k] = vadd(vadd(vmul(r[k][0], dx), vmul(r[k][1], dy)), vmul(r[k][2], dz));
        in_b = m_and(in_b, m_and(gt(hv[k], blo[k]), lt(hv[k], bhi[k])));
      }
      const unsigned mb = bits(in_b) & valid;
      if (!mb) continue;
      // Faces and cell borders decided in float where rounding cannot matter;
      // the other lanes take the exact path.
      vm near = m_none(), inside = in_b, closing_box = in_b;
      vi cells[3] = {cvtt(zero), cvtt(zero), cvtt(zero)};
      for (int k = 0; k < 3; ++k) {
        const vf a = vsub(hv[k], flo[k]), b = vsub(fhi[k], hv[k]);
        const vf ca = vsub(hv[k], fclo[k]), cb = vsub(fchi[k], hv[k]);
        near = m_or(near, m_or(m_or(lt(vabs(a), fm), lt(vabs(b), fm)),
                               m_or(lt(vabs(ca), fm), lt(vabs(cb), fm))));
        inside = m_and(inside, m_and(gt(a, zero), gt(b, zero)));
        closing_box = m_and(closing_box, m_and(gt(ca, zero), gt(cb, zero)));
        if (k < axes) {
          const vf f = vmul(a, fk[k]);
          cells[k] = cvtt(f);
          const vf fr = vsub(f, cvt(cells[k]));
          near = m_or(near, m_and(inside, m_or(lt(fr, ffm), gt(fr, ffm1))));
        }
        hv[k] = a;  // the height values of Fast events
      }
      // Lanes of the span's remainder (the original loop's scalar tail) take
      // the exact path, after every group of four.
      const unsigned tails =
          i + lanes > tail ? (valid & ~((1u << (tail > i ? tail - i : 0)) - 1)) : 0u;
      const unsigned m_tail = mb & tails;
      const unsigned m_near = bits(near) & mb & ~tails;
      const unsigned m_inside = bits(inside) & mb & ~m_near & ~tails;
      close += pop16(bits(closing_box) & mb & ~m_near & ~tails);
      if (!(m_near | m_inside | m_tail)) continue;
      alignas(64) float d2s[kLanes], hs[3][kLanes];
      alignas(64) int32_t cs[3][kLanes];
      vstore(d2s, d2);
      for (int k = 0; k < 3; ++k) {
        vstore(hs[k], hv[k]);
        if (k < axes) istore(cs[k], cells[k]);
      }
      auto fast = [&](int l) {
        out.index[n] = i + l;
        out.kind[n] = kScanFast;
        out.d2[n] = d2s[l];
        for (int k = 0; k < 3; ++k) {
          out.c[k][n] = k < axes ? cs[k][l] : 0;
          out.h[k][n] = hs[k][l];
        }
        ++n;
      };
      auto exact = [&](int l) {
        out.index[n] = i + l;
        out.kind[n] = kScanExact;
        out.d2[n] = d2s[l];
        ++n;
      };
      if (!m_near) {
#if defined(__AVX512F__)
        // Compressed whole-vector stores (up to 16 lanes past the events).
        const __mmask16 k = static_cast<__mmask16>(m_inside);
        const vi lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        _mm512_storeu_si512(out.index + n, _mm512_maskz_compress_epi32(
                                               k, _mm512_add_epi32(lane, _mm512_set1_epi32(i))));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out.kind + n), _mm_setzero_si128());
        _mm512_storeu_ps(out.d2 + n, _mm512_maskz_compress_ps(k, d2));
        for (int a = 0; a < 3; ++a) {
          _mm512_storeu_ps(out.h[a] + n, _mm512_maskz_compress_ps(k, hv[a]));
          _mm512_storeu_si512(out.c[a] + n, a < axes ? _mm512_maskz_compress_epi32(k, cells[a])
                                                     : _mm512_setzero_si512());
        }
        n += static_cast<int>(pop16(m_inside));
#else
        for (unsigned m = m_inside; m; m &= m - 1) fast(lowest(m));
#endif
      } else {
        // Per group of four: its exact points first (the original order).
        for (int g = 0; g < kLanes; g += 4) {
          const unsigned gm = 0xfu << g;
          for (unsigned m = m_near & gm; m; m &= m - 1) exact(lowest(m));
          for (unsigned m = m_inside & gm; m; m &= m - 1) fast(lowest(m));
        }
      }
      for (unsigned m = m_tail; m; m &= m - 1) exact(lowest(m));
    }
  }
  closing += close;
  return n;
}

}  // namespace

const PointScanKernels& kernels() {
  static const PointScanKernels k{&scan};
  return k;
}
