// Bodies of the occlusion kernels (contract in occlusion_kernels.hpp), plain
// loops written so that the compiler vectorizes them; included once per ISA
// inside its own namespace (occlusion_kernels.cpp, _avx2.cpp, _avx512.cpp).
// Nothing from the standard library is used: an inline std function
// instantiated with AVX-512 flags could be picked by the linker for baseline
// code. The including file turns off fused multiply-add contraction so that
// every path rounds alike.

namespace {

inline float min_f(float a, float b) { return a < b ? a : b; }
inline float max_f(float a, float b) { return a > b ? a : b; }
inline float abs_f(float a) { return a < 0 ? -a : a; }
inline int min_i(int a, int b) { return a < b ? a : b; }
inline int max_i(int a, int b) { return a > b ? a : b; }

// splitmix64's finalizer (occlusion.cpp's mix).
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

void mark_rays(const RayJob& j, uint8_t* vox, int32_t* scratch) {
  const int n = j.n;
  int32_t* __restrict kb = scratch;
  int32_t* __restrict ke = scratch + n;
  int32_t* __restrict idx = scratch + 2 * n;
  // Clip each ray p + t * ray, t in [0, 1], to each box [elo, ehi] in float;
  // an axis the ray is parallel to gets a huge inverse (inside: no limit,
  // outside: t0 > 1). Step k sits at t = (k + 0.5) / K: the steps in a box
  // are ceil(t0 K - 0.5) .. floor(t1 K - 0.5). A step marked lies in a box
  // up to the float rounding of the clip (each t_a is off by about the
  // rounding of p_a divided by |ray_h[a]|, which moves the position along
  // axis a by that rounding only): far below the 10 um by which the
  // caller's boxes exceed what is needed and the 5 um by which its voxel
  // box exceeds their AABB (RayJob). A ray's range is the hull of its
  // boxes' ranges: kb = the smallest first step, ke = the largest last one
  // (kb > ke: nothing to mark).
  const float K = static_cast<float>(j.steps);
  const int last = j.steps - 1;
  const float* __restrict X = j.x;
  const float* __restrict Y = j.y;
  const float* __restrict Z = j.z;
  const float sx = j.s[0], sy = j.s[1], sz = j.s[2];
  for (int i = 0; i < n; ++i) {
    kb[i] = 1 << 30;
    ke[i] = -1;
  }
  for (int c = 0; c < j.nclips; ++c) {
    const RayClip& cl = j.clips[c];
    float inv[3];
    for (int a = 0; a < 3; ++a) inv[a] = abs_f(cl.ray_h[a]) > 1e-30f ? 1.f / cl.ray_h[a] : 1e30f;
    // Scalars, not arrays: the vectorizer keeps them in registers.
    const float r00 = cl.R[0][0], r01 = cl.R[0][1], r02 = cl.R[0][2];
    const float r10 = cl.R[1][0], r11 = cl.R[1][1], r12 = cl.R[1][2];
    const float r20 = cl.R[2][0], r21 = cl.R[2][1], r22 = cl.R[2][2];
    const float lo0 = cl.elo[0], lo1 = cl.elo[1], lo2 = cl.elo[2];
    const float hi0 = cl.ehi[0], hi1 = cl.ehi[1], hi2 = cl.ehi[2];
    const float iv0 = inv[0], iv1 = inv[1], iv2 = inv[2];
    for (int i = 0; i < n; ++i) {
      const float dx = X[i] - sx, dy = Y[i] - sy, dz = Z[i] - sz;
      const float p0 = r00 * dx + r01 * dy + r02 * dz;
      const float p1 = r10 * dx + r11 * dy + r12 * dz;
      const float p2 = r20 * dx + r21 * dy + r22 * dz;
      const float a0 = (lo0 - p0) * iv0, b0 = (hi0 - p0) * iv0;
      const float a1 = (lo1 - p1) * iv1, b1 = (hi1 - p1) * iv1;
      const float a2 = (lo2 - p2) * iv2, b2 = (hi2 - p2) * iv2;
      const float t0 = max_f(max_f(0.f, min_f(a0, b0)), max_f(min_f(a1, b1), min_f(a2, b2)));
      const float t1 = min_f(min_f(1.f, max_f(a0, b0)), min_f(max_f(a1, b1), max_f(a2, b2)));
      // b = ceil(t0 K - 0.5), e = floor(t1 K - 0.5) (t0, t1 clamped to
      // [0, 1] first, so the conversions stay in range).
      const float y0 = min_f(t0, 1.f) * K - 0.5f;
      const int i0 = static_cast<int>(y0);
      const int b = i0 + (static_cast<float>(i0) < y0);
      const int e = min_i(last, static_cast<int>(max_f(t1, 0.f) * K + 0.5f) - 1);
      // t0 > t1: the ray misses this box; b > e: no step inside it.
      const bool hit = (t0 <= t1) & (b <= e);
      const int kbi = kb[i], kei = ke[i];
      kb[i] = hit && b < kbi ? b : kbi;
      ke[i] = hit && e > kei ? e : kei;
    }
  }
  const double ih = j.inv_h;
  // Box index of lattice voxel (gx, gy, gz): (gz d1 + gy) d0 + gx - base, in
  // wrapping 32-bit arithmetic (exact for the voxels of the box). Every mark
  // the clip allows lies in the box (RayJob), so there is no per-axis test;
  // min(index, dummy) only keeps a job that breaks that rule inside memory.
  const uint32_t d0 = static_cast<uint32_t>(j.dims[0]), d1 = static_cast<uint32_t>(j.dims[1]);
  const uint32_t base =
      (static_cast<uint32_t>(j.lat_lo[2]) * d1 + static_cast<uint32_t>(j.lat_lo[1])) * d0 +
      static_cast<uint32_t>(j.lat_lo[0]);
  const uint8_t slot = j.slot, next = static_cast<uint8_t>(j.slot + 1);
  const int dummy = j.dims[0] * j.dims[1] * j.dims[2];  // a slack byte past the box
  [[maybe_unused]] const uint32_t udummy = static_cast<uint32_t>(dummy);
#if defined(__AVX512F__)
  const __m512d vih = _mm512_set1_pd(ih);
  const __m256i vd0 = _mm256_set1_epi32(static_cast<int>(d0)),
                vd1 = _mm256_set1_epi32(static_cast<int>(d1));
  const __m256i vbase = _mm256_set1_epi32(static_cast<int>(base)), vdum = _mm256_set1_epi32(dummy);
#endif
  // The marks of a run of rays one after another in idx (each ray's lane
  // blocks overlap the next ray's start), then one pass storing them: no
  // loop exit per mark to mispredict. Runs of at most kRun marks keep idx in
  // the L1 cache with the box.
  constexpr int kRun = 2048;
  auto store = [&](int total) {
    if (slot == 0) {
      // The first (often only) camera: plain stores (no load on the path).
      // Unrolled: one taken branch per eight stores, so the loop is not
      // held to one store per cycle by the branch.
      int t = 0;
      for (; t + 8 <= total; t += 8) {
        vox[idx[t]] = 1;
        vox[idx[t + 1]] = 1;
        vox[idx[t + 2]] = 1;
        vox[idx[t + 3]] = 1;
        vox[idx[t + 4]] = 1;
        vox[idx[t + 5]] = 1;
        vox[idx[t + 6]] = 1;
        vox[idx[t + 7]] = 1;
      }
      for (; t < total; ++t) vox[idx[t]] = 1;
    } else {
      for (int t = 0; t < total; ++t) {
        uint8_t& v = vox[idx[t]];
        v = v == slot ? next : v;
      }
    }
  };
  int total = 0;
  for (int i = 0; i < n; ++i) {
    const int m = ke[i] - kb[i] + 1;
    if (m <= 0) continue;
    // Whole vectors: the range is rounded up to 16 steps (8 on AVX-512; u
    // has 16 padding entries); the extra lanes are overwritten by the next
    // ray's marks or left past the end of the run.
    const int m16 = (m + 15) & ~15;
    if (total + m16 > kRun) {
      store(total);
      total = 0;
    }
    const double px = X[i], py = Y[i], pz = Z[i];
    const double* __restrict ux = j.ur[0] + kb[i];
    const double* __restrict uy = j.ur[1] + kb[i];
    const double* __restrict uz = j.ur[2] + kb[i];
    int32_t* __restrict out = idx + total;
#if defined(__AVX512F__)
    {
      // Eight lanes at a time (the same operations as the loop below, one
      // register of doubles per axis): a ray takes ceil(m / 8) blocks, not
      // two per 16 steps (with 12 marks a ray on average, 16-step blocks
      // left almost half the lanes unused; measured 11 % faster).
      const __m512d vpx = _mm512_set1_pd(px), vpy = _mm512_set1_pd(py), vpz = _mm512_set1_pd(pz);
      auto unit = [&](int o) {
        const __m256i gx =
            _mm512_cvttpd_epi32(_mm512_mul_pd(_mm512_add_pd(vpx, _mm512_loadu_pd(ux + o)), vih));
        const __m256i gy =
            _mm512_cvttpd_epi32(_mm512_mul_pd(_mm512_add_pd(vpy, _mm512_loadu_pd(uy + o)), vih));
        const __m256i gz =
            _mm512_cvttpd_epi32(_mm512_mul_pd(_mm512_add_pd(vpz, _mm512_loadu_pd(uz + o)), vih));
        const __m256i v = _mm256_sub_epi32(
            _mm256_add_epi32(
                _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(gz, vd1), gy), vd0), gx),
            vbase);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + o), _mm256_min_epu32(v, vdum));
      };
      for (int t = 0; t < m; t += 8) unit(t);
    }
#else
    for (int t = 0; t < m16; ++t) {
      const uint32_t gx = static_cast<uint32_t>(static_cast<int>((px + ux[t]) * ih));
      const uint32_t gy = static_cast<uint32_t>(static_cast<int>((py + uy[t]) * ih));
      const uint32_t gz = static_cast<uint32_t>(static_cast<int>((pz + uz[t]) * ih));
      const uint32_t v = (gz * d1 + gy) * d0 + gx - base;
      out[t] = static_cast<int32_t>(v < udummy ? v : udummy);
    }
#endif
    total += m;
  }
  store(total);
  vox[dummy] = 0;
}

// The voxels of the box at `want`, in increasing index order; every byte of
// the box is reset to 0. Chunks without a mark are skipped after one test.
int list_voxels(uint8_t* __restrict vox, int n, uint8_t want, int32_t* __restrict list) {
  int c = 0, i = 0;
#if defined(__AVX512F__)
  const __m512i w = _mm512_set1_epi8(static_cast<char>(want));
  const __m512i zero = _mm512_setzero_si512();
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (; i + 64 <= n; i += 64) {
    const __m512i v = _mm512_loadu_si512(vox + i);
    if (!_mm512_test_epi8_mask(v, v)) continue;
    _mm512_storeu_si512(vox + i, zero);
    const uint64_t m = _mm512_cmpeq_epi8_mask(v, w);
    // Four groups of 16: the positions of the marked bytes, packed to the
    // front of a register (a plain data move), then stored whole (the list
    // has 64 entries of room past its end).
    for (int q = 0; q < 4; ++q) {
      const __mmask16 mq = static_cast<__mmask16>(m >> (16 * q));
      const __m512i pos = _mm512_add_epi32(iota, _mm512_set1_epi32(i + 16 * q));
      _mm512_storeu_si512(list + c, _mm512_maskz_compress_epi32(mq, pos));
      c += __builtin_popcount(mq);
    }
  }
#elif defined(__AVX2__)
  const __m256i w = _mm256_set1_epi8(static_cast<char>(want));
  const __m256i zero = _mm256_setzero_si256();
  for (; i + 32 <= n; i += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(vox + i));
    if (_mm256_testz_si256(v, v)) continue;
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(vox + i), zero);
    uint32_t m = static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(v, w)));
    for (; m; m &= m - 1) list[c++] = i + __builtin_ctz(m);
  }
#else
  for (; i + 8 <= n; i += 8) {
    uint64_t v;
    __builtin_memcpy(&v, vox + i, 8);
    if (!v) continue;
    for (int b = 0; b < 8; ++b) {
      list[c] = i + b;
      c += vox[i + b] == want;
      vox[i + b] = 0;
    }
  }
#endif
  for (; i < n; ++i) {
    list[c] = i;
    c += vox[i] == want;
    vox[i] = 0;
  }
  return c;
}

void lattice(const LatticeJob& j, const LatticeOut& o) {
  const double s0 = j.s[0], s1 = j.s[1], s2 = j.s[2], h = j.h;
  const int l0 = j.lat_lo[0], l1 = j.lat_lo[1], l2 = j.lat_lo[2];
  const int d0 = j.dims[0], d01 = j.dims[0] * j.dims[1];
  // Box index -> (x, y, z) in double: (i + 0.5) / d is at least 0.5 / d
  // from an integer, far more than the rounding of the product.
  const double inv0 = 1.0 / d0, inv01 = 1.0 / d01;
  const int32_t* __restrict idx = j.idx;
  double* __restrict dx = o.dx;
  double* __restrict dy = o.dy;
  double* __restrict dz = o.dz;
  uint64_t* __restrict key = o.key;
  for (int i = 0; i < j.n; ++i) {
    const int v = idx[i];
    const int z = static_cast<int>((v + 0.5) * inv01);
    const int rest = v - z * d01;
    const int y = static_cast<int>((rest + 0.5) * inv0);
    const int gx = rest - y * d0 + l0, gy = y + l1, gz = z + l2;
    // As occlusion.cpp's voxel_key.
    key[i] = (static_cast<uint64_t>(static_cast<uint32_t>(gx)) << 42) ^
             (static_cast<uint64_t>(static_cast<uint32_t>(gy)) << 21) ^
             static_cast<uint64_t>(static_cast<uint32_t>(gz));
    // As Setup::to_hand's difference for the corner (gx, gy, gz) * h.
    dx[i] = gx * h - s0;
    dy[i] = gy * h - s1;
    dz[i] = gz * h - s2;
  }
}

// One run of corners(): voxels begin .. begin + n into hx.. from index 0,
// the kept ones first; returns their count.
int corners_run(const VoxelJob& j, int begin, int n, float* __restrict hx, float* __restrict hy,
                float* __restrict hz, float* const* g, uint64_t* __restrict key,
                int32_t* __restrict keep) {
  // Scalars, not arrays: the vectorizer keeps them in registers.
  const double r00 = j.R[0][0], r01 = j.R[0][1], r02 = j.R[0][2];
  const double r10 = j.R[1][0], r11 = j.R[1][1], r12 = j.R[1][2];
  const double r20 = j.R[2][0], r21 = j.R[2][1], r22 = j.R[2][2];
  const double lo0 = j.rlo[0], lo1 = j.rlo[1], lo2 = j.rlo[2];
  const double hi0 = j.rhi[0], hi1 = j.rhi[1], hi2 = j.rhi[2];
  const double* __restrict dx_ = j.dx + begin;
  const double* __restrict dy_ = j.dy + begin;
  const double* __restrict dz_ = j.dz + begin;
  const int ng = j.ng;
  int m = 0, first = 0;
#ifdef __AVX512F__
  // Eight at a time: the loops below in one, with the same operations lane
  // by lane, the kept lanes packed with the compress instructions (plain
  // data moves). Storing eight lanes at m <= i only overwrites entries
  // already used.
  {
    const __m512d v00 = _mm512_set1_pd(r00), v01 = _mm512_set1_pd(r01), v02 = _mm512_set1_pd(r02);
    const __m512d v10 = _mm512_set1_pd(r10), v11 = _mm512_set1_pd(r11), v12 = _mm512_set1_pd(r12);
    const __m512d v20 = _mm512_set1_pd(r20), v21 = _mm512_set1_pd(r21), v22 = _mm512_set1_pd(r22);
    const __m512d vl0 = _mm512_set1_pd(lo0), vl1 = _mm512_set1_pd(lo1), vl2 = _mm512_set1_pd(lo2);
    const __m512d vh0 = _mm512_set1_pd(hi0), vh1 = _mm512_set1_pd(hi1), vh2 = _mm512_set1_pd(hi2);
    auto row = [](__m512d r0, __m512d r1, __m512d r2, __m512d x, __m512d y, __m512d z) {
      return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(r0, x), _mm512_mul_pd(r1, y)),
                           _mm512_mul_pd(r2, z));
    };
    for (; first + 8 <= n; first += 8) {
      const int i = first;
      const __m512d dx = _mm512_loadu_pd(dx_ + i), dy = _mm512_loadu_pd(dy_ + i),
                    dz = _mm512_loadu_pd(dz_ + i);
      const __m512d a = row(v00, v01, v02, dx, dy, dz);
      const __m512d b = row(v10, v11, v12, dx, dy, dz);
      const __m512d c = row(v20, v21, v22, dx, dy, dz);
      __mmask8 mk = _mm512_cmp_pd_mask(a, vl0, _CMP_GE_OQ);
      mk = _mm512_mask_cmp_pd_mask(mk, a, vh0, _CMP_LE_OQ);
      mk = _mm512_mask_cmp_pd_mask(mk, b, vl1, _CMP_GE_OQ);
      mk = _mm512_mask_cmp_pd_mask(mk, b, vh1, _CMP_LE_OQ);
      mk = _mm512_mask_cmp_pd_mask(mk, c, vl2, _CMP_GE_OQ);
      mk = _mm512_mask_cmp_pd_mask(mk, c, vh2, _CMP_LE_OQ);
      _mm256_storeu_ps(hx + m, _mm256_maskz_compress_ps(mk, _mm512_cvtpd_ps(a)));
      _mm256_storeu_ps(hy + m, _mm256_maskz_compress_ps(mk, _mm512_cvtpd_ps(b)));
      _mm256_storeu_ps(hz + m, _mm256_maskz_compress_ps(mk, _mm512_cvtpd_ps(c)));
      for (int r = 0; r < ng; ++r)
        _mm256_storeu_ps(g[r] + m,
                         _mm256_maskz_compress_ps(mk, _mm256_loadu_ps(j.g[r] + begin + i)));
      if (j.key)
        _mm512_storeu_si512(key + m,
                            _mm512_maskz_compress_epi64(mk, _mm512_loadu_si512(j.key + begin + i)));
      m += __builtin_popcount(mk);
    }
  }
#endif
  // As Setup::to_hand, in double; the jitter takes the corners in float.
  // (The voxels from `first` on, written from m on: m <= first.)
  for (int i = first; i < n; ++i) {
    const double dx = dx_[i], dy = dy_[i], dz = dz_[i];
    const double a = r00 * dx + r01 * dy + r02 * dz;
    const double b = r10 * dx + r11 * dy + r12 * dz;
    const double c = r20 * dx + r21 * dy + r22 * dz;
    hx[i] = static_cast<float>(a);
    hy[i] = static_cast<float>(b);
    hz[i] = static_cast<float>(c);
    keep[i] = (a >= lo0) & (a <= hi0) & (b >= lo1) & (b <= hi1) & (c >= lo2) & (c <= hi2);
  }
  // Branch-free compaction (in place for the corners: the write index never
  // passes the read one) of the voxels that can reach the cuboid, with
  // their quantiles.
  for (int i = first; i < n; ++i) {
    const int k = keep[i];
    hx[m] = hx[i];
    hy[m] = hy[i];
    hz[m] = hz[i];
    for (int r = 0; r < ng; ++r) g[r][m] = j.g[r][begin + i];
    if (j.key) key[m] = j.key[begin + i];
    m += k;
  }
  return m;
}

int corners(const VoxelJob& j, const VoxelOut& o) {
  // Runs of kCornerRun voxels: the keep flags stay in the L1 cache. The
  // kept voxels of a run go right after those of the runs before (at most
  // as far as the run's own start).
  int m = 0;
  float* g[kMaxQuantileSets];
  for (int begin = 0; begin < j.n; begin += kCornerRun) {
    const int n = min_i(kCornerRun, j.n - begin);
    for (int r = 0; r < j.ng; ++r) g[r] = o.g[r] + m;
    m += corners_run(j, begin, n, o.hx + m, o.hy + m, o.hz + m, g, j.key ? o.key + m : nullptr,
                     o.scratch);
  }
  return m;
}

void hashes(const uint64_t* __restrict key, int n, uint64_t salt, uint64_t* __restrict out) {
  for (int i = 0; i < n; ++i) out[i] = mix64(key[i] + salt);
}

void quantiles(const uint64_t* __restrict hash, int n, int shift, const float* __restrict table,
               float* __restrict g) {
  int i = 0;
#if defined(__AVX512F__)
  // The 64-entry table in four registers: two permutes pick from entries
  // 0..31 and 32..63, bit 5 of the index chooses (plain data moves: the
  // same values as the loop below).
  const __m128i sh = _mm_cvtsi32_si128(shift);
  const __m512i low6 = _mm512_set1_epi32(63), bit5 = _mm512_set1_epi32(32);
  const __m512 t0 = _mm512_loadu_ps(table), t1 = _mm512_loadu_ps(table + 16);
  const __m512 t2 = _mm512_loadu_ps(table + 32), t3 = _mm512_loadu_ps(table + 48);
  for (; i + 16 <= n; i += 16) {
    const __m512i h0 = _mm512_srl_epi64(_mm512_loadu_si512(hash + i), sh);
    const __m512i h1 = _mm512_srl_epi64(_mm512_loadu_si512(hash + i + 8), sh);
    const __m512i idx =
        _mm512_and_si512(_mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi64_epi32(h0)),
                                            _mm512_cvtepi64_epi32(h1), 1),
                         low6);
    const __m512 lo = _mm512_permutex2var_ps(t0, idx, t1);
    const __m512 hi = _mm512_permutex2var_ps(t2, idx, t3);
    _mm512_storeu_ps(g + i, _mm512_mask_blend_ps(_mm512_test_epi32_mask(idx, bit5), lo, hi));
  }
#elif defined(__AVX2__)
  const __m128i sh = _mm_cvtsi32_si128(shift);
  const __m256i low6 = _mm256_set1_epi32(63);
  const __m256i pick = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  for (; i + 8 <= n; i += 8) {
    const __m256i h0 =
        _mm256_srl_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(hash + i)), sh);
    const __m256i h1 =
        _mm256_srl_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(hash + i + 4)), sh);
    // The low 32 bits of each 64-bit lane, in order.
    const __m256i l0 = _mm256_permutevar8x32_epi32(h0, pick);
    const __m256i l1 = _mm256_permutevar8x32_epi32(h1, pick);
    const __m256i idx = _mm256_and_si256(_mm256_permute2x128_si256(l0, l1, 0x20), low6);
    _mm256_storeu_ps(g + i, _mm256_i32gather_ps(table, idx, 4));
  }
#endif
  for (; i < n; ++i) g[i] = table[(hash[i] >> shift) & 63];
}

// The corners shifted by their quantiles g along jh (float, as
// occlusion_jitter): the cells of the three projections, q_p = row * S +
// col, or S * S + i % 16 for a point outside (sixteen dummy cells in turn:
// one would chain every outside point's update through one memory
// location), their values in fixed point (0 outside), and the ranges of the
// cell coordinates of the points inside. All lanes 32 bits wide: one loop
// vectorizes at full width.
__attribute__((noinline)) void shifted_cells(const JitterJob& j, int begin, int n,
                                             const float* __restrict g, uint64_t* __restrict w0,
                                             uint64_t* __restrict w1, uint64_t* __restrict w2,
                                             int32_t* range) {
  const int S = j.size, dummy = S * S, last = S - 1;
  const float* __restrict hx = j.hx + begin;
  const float* __restrict hy = j.hy + begin;
  const float* __restrict hz = j.hz + begin;
  const float jh0 = j.jh[0], jh1 = j.jh[1], jh2 = j.jh[2];
  const float x0 = j.x0, x1 = j.x1, y0 = j.y0, y1 = j.y1, z0 = j.z0, z1 = j.z1;
  const float k0 = j.k0, k1 = j.k1, k2 = j.k2;
  // value * scale (a power of two, so the product is exact), truncated.
  const float iu0 = j.iu0 * j.scale, iu1 = j.iu1 * j.scale, iu2 = j.iu2 * j.scale;
  int lo0 = range[0], hi0 = range[1], lo1 = range[2], hi1 = range[3], lo2 = range[4],
      hi2 = range[5], count = range[6];
  int i = 0;
#if defined(__AVX512F__)
  // The loop below written out for AVX-512: the same operations lane by
  // lane, but each projection's cells and values interleaved into their
  // 64-bit words with two unpacks (the words of 16 corners come out in the
  // order 0 1 4 5 8 9 12 13, 2 3 6 7 ...: the scatter adds integers, so the
  // order does not matter).
  {
    const __m512 vjh0 = _mm512_set1_ps(jh0), vjh1 = _mm512_set1_ps(jh1), vjh2 = _mm512_set1_ps(jh2);
    const __m512 vx0 = _mm512_set1_ps(x0), vx1 = _mm512_set1_ps(x1), vy0 = _mm512_set1_ps(y0),
                 vy1 = _mm512_set1_ps(y1), vz0 = _mm512_set1_ps(z0), vz1 = _mm512_set1_ps(z1);
    const __m512 vk0 = _mm512_set1_ps(k0), vk1 = _mm512_set1_ps(k1), vk2 = _mm512_set1_ps(k2);
    const __m512 vu0 = _mm512_set1_ps(iu0), vu1 = _mm512_set1_ps(iu1), vu2 = _mm512_set1_ps(iu2);
    const __m512i vlast = _mm512_set1_epi32(last), vS = _mm512_set1_epi32(S);
    const __m512i vdummy =
        _mm512_add_epi32(_mm512_set1_epi32(dummy),
                         _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
    __m512i vlo0 = _mm512_set1_epi32(lo0), vhi0 = _mm512_set1_epi32(hi0);
    __m512i vlo1 = _mm512_set1_epi32(lo1), vhi1 = _mm512_set1_epi32(hi1);
    __m512i vlo2 = _mm512_set1_epi32(lo2), vhi2 = _mm512_set1_epi32(hi2);
    auto store_words = [](uint64_t* w, __m512i q, __m512i a) {
      _mm512_storeu_si512(w, _mm512_unpacklo_epi32(q, a));
      _mm512_storeu_si512(w + 8, _mm512_unpackhi_epi32(q, a));
    };
    for (; i + 16 <= n; i += 16) {
      const __m512 gv = _mm512_loadu_ps(g + i);
      const __m512 qx = _mm512_add_ps(_mm512_loadu_ps(hx + i), _mm512_mul_ps(gv, vjh0));
      const __m512 qy = _mm512_add_ps(_mm512_loadu_ps(hy + i), _mm512_mul_ps(gv, vjh1));
      const __m512 qz = _mm512_add_ps(_mm512_loadu_ps(hz + i), _mm512_mul_ps(gv, vjh2));
      __mmask16 in = _mm512_cmp_ps_mask(qx, vx0, _CMP_GT_OQ);
      in = _mm512_mask_cmp_ps_mask(in, qx, vx1, _CMP_LT_OQ);
      in = _mm512_mask_cmp_ps_mask(in, qy, vy0, _CMP_GT_OQ);
      in = _mm512_mask_cmp_ps_mask(in, qy, vy1, _CMP_LT_OQ);
      in = _mm512_mask_cmp_ps_mask(in, qz, vz0, _CMP_GT_OQ);
      in = _mm512_mask_cmp_ps_mask(in, qz, vz1, _CMP_LT_OQ);
      const __m512 e0 = _mm512_sub_ps(qx, vx0), e1 = _mm512_sub_ps(qy, vy0),
                   e2 = _mm512_sub_ps(qz, vz0);
      const __m512i a = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_mul_ps(e0, vk0)), vlast);
      const __m512i b = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_mul_ps(e1, vk1)), vlast);
      const __m512i c = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_mul_ps(e2, vk2)), vlast);
      const __m512i ra = _mm512_mullo_epi32(_mm512_sub_epi32(vlast, a), vS);
      const __m512i rc = _mm512_mullo_epi32(_mm512_sub_epi32(vlast, c), vS);
      const __m512i q0 = _mm512_mask_add_epi32(vdummy, in, ra, b);
      const __m512i q1 = _mm512_mask_add_epi32(vdummy, in, rc, b);
      const __m512i q2 = _mm512_mask_add_epi32(vdummy, in, rc, a);
      const __m512i a0 = _mm512_maskz_cvttps_epi32(in, _mm512_mul_ps(e2, vu2));
      const __m512i a1 = _mm512_maskz_cvttps_epi32(in, _mm512_mul_ps(e0, vu0));
      const __m512i a2 = _mm512_maskz_cvttps_epi32(in, _mm512_mul_ps(e1, vu1));
      store_words(w0 + i, q0, a0);
      store_words(w1 + i, q1, a1);
      store_words(w2 + i, q2, a2);
      vlo0 = _mm512_mask_min_epi32(vlo0, in, vlo0, a);
      vlo1 = _mm512_mask_min_epi32(vlo1, in, vlo1, b);
      vlo2 = _mm512_mask_min_epi32(vlo2, in, vlo2, c);
      vhi0 = _mm512_mask_max_epi32(vhi0, in, vhi0, a);
      vhi1 = _mm512_mask_max_epi32(vhi1, in, vhi1, b);
      vhi2 = _mm512_mask_max_epi32(vhi2, in, vhi2, c);
      count += __builtin_popcount(in);
    }
    lo0 = _mm512_reduce_min_epi32(vlo0);
    lo1 = _mm512_reduce_min_epi32(vlo1);
    lo2 = _mm512_reduce_min_epi32(vlo2);
    hi0 = _mm512_reduce_max_epi32(vhi0);
    hi1 = _mm512_reduce_max_epi32(vhi1);
    hi2 = _mm512_reduce_max_epi32(vhi2);
  }
#endif
  for (; i < n; ++i) {
    const float qx = hx[i] + g[i] * jh0;
    const float qy = hy[i] + g[i] * jh1;
    const float qz = hz[i] + g[i] * jh2;
    // & rather than &&: every comparison is made, so the loop has no branch.
    const bool inside = (qx > x0) & (qx < x1) & (qy > y0) & (qy < y1) & (qz > z0) & (qz < z1);
    const float e0 = qx - x0, e1 = qy - y0, e2 = qz - z0;
    // Occlusion points are Dome's own jittered points: plain truncation
    // gives their cells (no border fallback). The voxels are within a few
    // centimetres of the cuboid, so the conversions stay in range.
    const int t0 = static_cast<int>(e0 * k0), t1 = static_cast<int>(e1 * k1),
              t2 = static_cast<int>(e2 * k2);
    const int a = t0 < last ? t0 : last, b = t1 < last ? t1 : last, c = t2 < last ? t2 : last;
    const int d = dummy + (i & 15);
    const uint32_t q0 = static_cast<uint32_t>(inside ? (last - a) * S + b : d);
    const uint32_t q1 = static_cast<uint32_t>(inside ? (last - c) * S + b : d);
    const uint32_t q2 = static_cast<uint32_t>(inside ? (last - c) * S + a : d);
    // Outside corners add nothing (their values may be out of range).
    const uint32_t a0 = inside ? static_cast<uint32_t>(static_cast<int>(e2 * iu2)) : 0u;
    const uint32_t a1 = inside ? static_cast<uint32_t>(static_cast<int>(e0 * iu0)) : 0u;
    const uint32_t a2 = inside ? static_cast<uint32_t>(static_cast<int>(e1 * iu1)) : 0u;
    // Cell and value in one word: the scatter loads one entry per update.
    w0[i] = uint64_t{a0} << 32 | q0;
    w1[i] = uint64_t{a1} << 32 | q1;
    w2[i] = uint64_t{a2} << 32 | q2;
    // Written as "x < m ? x : m" (min_i's operand order does not vectorize).
    const int am = inside ? a : S, bm = inside ? b : S, cm = inside ? c : S;
    const int ax = inside ? a : -1, bx = inside ? b : -1, cx = inside ? c : -1;
    lo0 = am < lo0 ? am : lo0;
    lo1 = bm < lo1 ? bm : lo1;
    lo2 = cm < lo2 ? cm : lo2;
    hi0 = ax > hi0 ? ax : hi0;
    hi1 = bx > hi1 ? bx : hi1;
    hi2 = cx > hi2 ? cx : hi2;
    count += inside;
  }
  range[0] = lo0;
  range[1] = hi0;
  range[2] = lo1;
  range[3] = hi1;
  range[4] = lo2;
  range[5] = hi2;
  range[6] = count;
}

void jitter(const JitterJob& j, const JitterOut& o) {
  const int S = j.size;
  int32_t* range = o.range;
  range[0] = range[2] = range[4] = S;
  range[1] = range[3] = range[5] = -1;
  range[6] = 0;
  uint64_t* __restrict acc0 = o.acc[0];
  uint64_t* __restrict acc1 = o.acc[1];
  uint64_t* __restrict acc2 = o.acc[2];
  const uint64_t unit = j.unit;
  // Blocks of kJitterBlock corners: the intermediate arrays stay in the L1
  // cache. Per block the geometry, then the three scatters (integer adds: the order does not
  // matter; points outside the cuboid go to the dummy cells).
  for (int begin = 0; begin < j.n; begin += kJitterBlock) {
    const int n = min_i(kJitterBlock, j.n - begin);
    shifted_cells(j, begin, n, j.g + begin, o.e0, o.e1, o.e2, range);
    const uint64_t* __restrict e0 = o.e0;
    const uint64_t* __restrict e1 = o.e1;
    const uint64_t* __restrict e2 = o.e2;
    // One loop of three independent read-modify-writes (a third faster than
    // three loops on the machine this was tuned on).
    for (int i = 0; i < n; ++i) {
      const uint64_t u0 = e0[i], u1 = e1[i], u2 = e2[i];
      acc0[static_cast<uint32_t>(u0)] += unit + (u0 >> 32);
      acc1[static_cast<uint32_t>(u1)] += unit + (u1 >> 32);
      acc2[static_cast<uint32_t>(u2)] += unit + (u2 >> 32);
    }
  }
}

// Non-negative floats order like their bit patterns: the maxima and minima
// in occlusion_means are integer reductions, which vectorize (float ones
// would need -ffast-math).
float occlusion_means(uint64_t* acc, int count_shift, double inv_scale, int S, int r0, int r1,
                      int c0, int c1, float* scratch, float* top_out) {
  const int w = c1 - c0 + 1;
  const uint64_t mask = (uint64_t{1} << count_shift) - 1;
  const float inv = static_cast<float>(inv_scale);
  // One flat run of cells from (r0, c0) to (r1, c1) (the cells between rows
  // outside the box are empty): the means into scratch (+inf for an empty
  // cell), their largest (top) and the smallest of the non-empty cells; the
  // accumulators are cleared as they are read. An empty cell has sum 0, so
  // its "mean" is 0 and cannot raise the top. One loop, so one reduction
  // rather than one per row.
  const int first = r0 * S + c0, count = (r1 - r0) * S + w;
  uint64_t* __restrict ar = acc + first;
  float* __restrict mean = scratch;
  const float empty = __builtin_inff();
  int32_t top_bits = 0, low_bits = 0x7f800000;  // +inf
  for (int i = 0; i < count; ++i) {
    const uint64_t a = ar[i];
    ar[i] = 0;
    // Both below 2^53, each rounded once to float (an int64 -> float
    // conversion rounds correctly, as did int64 -> double -> float); a
    // float division (twice the lanes of a double one, which would dominate
    // this loop); inv_scale is a power of two.
    const float c = static_cast<float>(static_cast<int64_t>(a >> count_shift));
    const float sum = static_cast<float>(static_cast<int64_t>(a & mask));
    const float m = sum / (c > 1.f ? c : 1.f) * inv;
    mean[i] = a != 0 ? m : empty;
    int32_t bits;
    __builtin_memcpy(&bits, &m, sizeof bits);
    top_bits = bits > top_bits ? bits : top_bits;
    const int32_t lb = a != 0 ? bits : 0x7f800000;
    low_bits = lb < low_bits ? lb : low_bits;
  }
  float top, low;
  __builtin_memcpy(&top, &top_bits, sizeof top);
  __builtin_memcpy(&low, &low_bits, sizeof low);
  *top_out = top;
  // Float subtraction is monotonic, so the largest value is top - (smallest
  // mean).
  return low_bits == 0x7f800000 ? 0.f : top - low;
}

float occlusion_plane(uint64_t* acc, int count_shift, double inv_scale, int S, int r0, int r1,
                      int c0, int c1, float* plane, float* scratch) {
  float top;
  const float largest =
      occlusion_means(acc, count_shift, inv_scale, S, r0, r1, c0, c1, scratch, &top);
  // Row by row into the padded plane: top - mean where there are points
  // (means are >= +0, an empty cell's +inf gives -inf, raised to 0).
  const int P = S + 2, w = c1 - c0 + 1;
  for (int y = r0; y <= r1; ++y) {
    const float* __restrict mr = scratch + (y - r0) * S;
    float* __restrict pr = plane + (y + 1) * P + c0 + 1;
    for (int x = 0; x < w; ++x) {
      const float v = top - mr[x];
      pr[x] = v > 0.f ? v : 0.f;
    }
  }
  return largest;
}

// The per-pixel median of three images: max(min(a, b), min(max(a, b), c)),
// with std::min / std::max's operand order (so even signed zeros come out as
// they did).
void median3(const float* __restrict a, const float* __restrict b, const float* __restrict c, int n,
             float* __restrict out) {
  for (int i = 0; i < n; ++i) {
    const float x = a[i], y = b[i], z = c[i];
    const float lo = y < x ? y : x, hi = x < y ? y : x;
    const float m = z < hi ? z : hi;
    out[i] = lo < m ? m : lo;
  }
}

}  // namespace

const OcclusionKernels& kernels() {
  static const OcclusionKernels k{&mark_rays,       &list_voxels, &lattice, &corners,
                                  &hashes,          &quantiles,   &jitter,  &occlusion_plane,
                                  &occlusion_means, &median3};
  return k;
}
