// The fast grasp-image encoder. Per candidate: one pass over the points of the
// grid rows that overlap the candidate's cuboid (15ch: the whole GPD
// neighbourhood, which also casts the occlusion), accumulating per cell what
// GPD's running formulas end up with:
//  * normals: GPD's update v += (m - v) / |v| leaves (to float rounding) the
//    last point's m in its neighbourhood order, which is increasing distance
//    from the sample, so each cell keeps the farthest point (float squared
//    distance, as PCL's radius search sorts them);
//  * height map and occlusion: per-cell means (order-free sums).
// Then GPD's dilation and min-max scaling (image_ops). docs/encoders.md.
#include "dome/encoders/grasp_image.hpp"

#include <emmintrin.h>  // SSE2: baseline x86-64

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"
#include "dome/encoders/point_scan_kernels.hpp"
#include "dome/engine/error.hpp"

namespace dome {

int grasp_image_channels(GraspImageKind kind) {
  switch (kind) {
    case GraspImageKind::Gpd15:
      return 15;
    case GraspImageKind::Gpd12:
      return 12;
    case GraspImageKind::Gpd3:
      return 3;
    case GraspImageKind::Qd4:
      return 4;
  }
  return 0;
}

GraspImageKind grasp_image_kind_from_channels(int channels) {
  switch (channels) {
    case 15:
      return GraspImageKind::Gpd15;
    case 12:
      return GraspImageKind::Gpd12;
    case 3:
      return GraspImageKind::Gpd3;
    case 4:
      return GraspImageKind::Qd4;
  }
  throw Error("grasp images: channels must be 15, 12, 3 or 4, got " + std::to_string(channels));
}

const char* grasp_image_kind_name(GraspImageKind kind) {
  switch (kind) {
    case GraspImageKind::Gpd15:
      return "15ch";
    case GraspImageKind::Gpd12:
      return "12ch";
    case GraspImageKind::Gpd3:
      return "3ch";
    case GraspImageKind::Qd4:
      return "4ch";
  }
  return "?";
}

namespace grasp_detail {

Layout layout_of(GraspImageKind kind) {
  switch (kind) {
    case GraspImageKind::Gpd15:
      return {15, 3, true, true, {0, 5, 10}, {3, 8, 13}, {4, 9, 14}};
    case GraspImageKind::Gpd12:
      return {12, 3, true, false, {0, 4, 8}, {3, 7, 11}, {-1, -1, -1}};
    case GraspImageKind::Gpd3:
      return {3, 1, false, false, {0, -1, -1}, {-1, -1, -1}, {-1, -1, -1}};
    case GraspImageKind::Qd4:
      return {4, 1, true, false, {0, -1, -1}, {3, -1, -1}, {-1, -1, -1}};
  }
  throw Error("grasp images: unknown kind");
}

}  // namespace grasp_detail

using namespace grasp_detail;

GraspImageEncoder::GraspImageEncoder(GraspImageKind kind, ImageGeometry image, HandGeometry hand,
                                     OcclusionParams occlusion)
    : kind_(kind), image_(image), hand_(hand), occlusion_(occlusion) {
  image_.num_channels = grasp_image_channels(kind);
  image_.validate();
  hand_.validate();
  if (!(occlusion_.voxel_size > 0) || !std::isfinite(occlusion_.voxel_size))
    throw Error("grasp images: occlusion voxel_size must be positive");
  if (occlusion_.steps < 0 || occlusion_.steps > 100000)
    throw Error("grasp images: occlusion steps must be in 0..100000");
  if (occlusion_.realizations < 1 || occlusion_.realizations > grasp_detail::kMaxRealizations ||
      occlusion_.realizations % 2 == 0)
    throw Error("grasp images: occlusion realizations must be odd, 1..15");
}

double GraspImageEncoder::neighbourhood_radius() const {
  return std::max({image_.volume_depth, image_.volume_height / 2, image_.volume_width});
}

namespace grasp_detail {

Setup make_setup(const Job& job, const HandFrame& f) {
  Setup st;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) st.R[r][c] = f.rotation(c, r);
  for (int k = 0; k < 3; ++k) {
    st.s[k] = f.sample[k];
    st.sf[k] = static_cast<float>(f.sample[k]);
  }
  st.radius2 = static_cast<float>(job.radius * job.radius);
  const ImageGeometry& g = *job.image;
  st.size = g.image_size;
  st.x0 = f.bottom;
  st.x1 = f.bottom + g.volume_depth;
  st.y0 = f.center - g.volume_width / 2;
  st.y1 = f.center + g.volume_width / 2;
  st.z0 = -g.volume_height;
  st.z1 = g.volume_height;
  st.sx = g.volume_depth;
  st.sy = g.volume_width;
  st.sz = 2 * g.volume_height;
  st.cell = 1.0 / g.image_size;
  st.iu0 = 1.0 / g.volume_depth;
  st.iu1 = 1.0 / g.volume_width;
  st.iu2 = 1.0 / (2 * g.volume_height);
  st.k0 = g.image_size * st.iu0;
  st.k1 = g.image_size * st.iu1;
  st.k2 = g.image_size * st.iu2;
  const HandGeometry& h = *job.hand;
  st.cb = f.bottom;
  st.ct = f.top;
  st.cc = f.center;
  st.chalf = (h.hand_outer_diameter - 2 * h.finger_width) / 2;
  st.chh = h.hand_height;
  return st;
}

}  // namespace grasp_detail

namespace {

// The calling thread's accumulators, all zero between candidates.
Accum& thread_accum(int cells) {
  thread_local Accum a;
  if (static_cast<int>(a.cells[0].size()) != cells)
    for (int p = 0; p < 3; ++p) {
      a.cells[p].assign(cells, CellAcc{0, 0, 0, 0.0});
      a.touched[p].assign(cells, 0);
      a.ntouched[p] = 0;
    }
  return a;
}

template <int NP, bool HEIGHT>
inline void update_cells(Accum& A, const int cell[3], const double value[3], float d2,
                         uint32_t index, uint32_t w, const uint32_t* input_index) {
  uint32_t bits;
  std::memcpy(&bits, &d2, sizeof bits);
  const uint64_t key = static_cast<uint64_t>(bits) << 32 | input_index[index];
  for (int p = 0; p < NP; ++p) {
    const int c = cell[p];
    CellAcc& a = A.cells[p][c];
    const uint32_t count = a.count;
    // Branch-free: record the cell, keep the larger key (an untouched cell
    // has key 0 and count 0: any point wins, >= admits the key 0 itself).
    A.touched[p][A.ntouched[p]] = c;
    A.ntouched[p] += count == 0;
    a.count = count + w;
    if (HEIGHT) a.hsum += w * value[p];
    const uint64_t old = a.key;
    const bool better = key >= old;
    a.key = better ? key : old;
    a.win = better ? index : a.win;
  }
}

// Cells of the three projections from the three cell indices.
inline void projection_cells(int S, int c0, int c1, int c2, int cell[3]) {
  cell[0] = (S - 1 - c0) * S + c1;
  cell[1] = (S - 1 - c2) * S + c1;
  cell[2] = (S - 1 - c2) * S + c0;
}

// Exact path: GPD's double arithmetic for a point inside the cuboid.
template <int NP, bool HEIGHT>
inline void add_point(const Setup& st, Accum& A, double hx, double hy, double hz, float d2,
                      uint32_t index, uint32_t w, const uint32_t* input_index) {
  const int S = st.size;
  const double e0 = hx - st.x0, e1 = hy - st.y0, e2 = hz - st.z0;
  const int c0 = cell_of(e0, st.sx, st.k0, st.cell, S);
  const int c1 = cell_of(e1, st.sy, st.k1, st.cell, S);
  const int c2 = (NP == 3) ? cell_of(e2, st.sz, st.k2, st.cell, S) : 0;
  int cell[3];
  projection_cells(S, c0, c1, c2, cell);
  const double value[3] = {e2 * st.iu2, e0 * st.iu0, e1 * st.iu1};
  update_cells<NP, HEIGHT>(A, cell, value, d2, index, w, input_index);
}

// Float constants of the fast path (float hand coordinates have errors below
// 1e-7 m here: a face or cell border closer than 1e-6 m / 2e-4 cell sends the
// point to the exact path, so the fast cells are exactly GPD's; the height
// values differ from the double ones by ~1e-7 relative).
struct FastSetup {
  float lo[3], hi[3];    // cuboid
  float clo[3], chi[3];  // closing region (as a box)
  float k[3];            // cells per metre
  double iu[3];
  int S;
  explicit FastSetup(const Setup& st) {
    const double l[3] = {st.x0, st.y0, st.z0}, h[3] = {st.x1, st.y1, st.z1};
    const double cl[3] = {st.cb, st.cc - st.chalf, -st.chh},
                 ch[3] = {st.ct, st.cc + st.chalf, st.chh};
    const double kk[3] = {st.k0, st.k1, st.k2}, ii[3] = {st.iu0, st.iu1, st.iu2};
    for (int j = 0; j < 3; ++j) {
      lo[j] = static_cast<float>(l[j]);
      hi[j] = static_cast<float>(h[j]);
      clo[j] = static_cast<float>(cl[j]);
      chi[j] = static_cast<float>(ch[j]);
      k[j] = static_cast<float>(kk[j]);
      iu[j] = ii[j];
    }
    S = st.size;
  }
};

// Event buffers of the point scan, per thread (kScanChunk points, at most
// kScanRanges ranges a call).
constexpr uint32_t kScanChunk = 1024;
constexpr int kScanRanges = 256;

ScanEvents thread_scan_events() {
  struct Buffers {
    std::vector<uint32_t> index;
    std::vector<uint8_t> kind;
    std::vector<float> d2, h[3];
    std::vector<int32_t> c[3];
    Buffers() : index(kScanChunk + 16), kind(kScanChunk + 16), d2(kScanChunk + 16) {
      for (int k = 0; k < 3; ++k) {
        h[k].resize(kScanChunk + 16);
        c[k].resize(kScanChunk + 16);
      }
    }
  };
  thread_local Buffers b;
  return ScanEvents{b.index.data(),
                    b.kind.data(),
                    b.d2.data(),
                    {b.c[0].data(), b.c[1].data(), b.c[2].data()},
                    {b.h[0].data(), b.h[1].data(), b.h[2].data()}};
}

template <int NP, bool HEIGHT, bool SHADOW>
void encode_one(const Job& job, const HandFrame& f, Workspace& ws, float* out, bool& empty,
                size_t& points, size_t& occluded) {
  const EncoderCloud& cloud = *job.cloud;
  const Setup st = make_setup(job, f);
  Accum& A = thread_accum(st.size * st.size);
  Eigen::Vector3d lo, hi;
  if (SHADOW) {
    // The whole neighbourhood: its centroid sets the occlusion direction and
    // every point may cast occlusion into the cuboid.
    lo = f.sample.array() - job.radius;
    hi = f.sample.array() + job.radius;
  } else {
    const double blo[3] = {std::min(st.x0, st.cb), std::min(st.y0, st.cc - st.chalf),
                           std::min(st.z0, -st.chh)};
    const double bhi[3] = {std::max(st.x1, st.ct), std::max(st.y1, st.cc + st.chalf),
                           std::max(st.z1, st.chh)};
    st.world_box(blo, bhi, lo, hi);
    lo = lo.cwiseMax((f.sample.array() - job.radius).matrix());
    hi = hi.cwiseMin((f.sample.array() + job.radius).matrix());
  }
  const float* X = cloud.x();
  const float* Y = cloud.y();
  const float* Z = cloud.z();
  const uint32_t* W = cloud.weight();
  size_t in_closing = 0, in_cuboid = 0;
  double csum[3] = {0, 0, 0};
  double cw = 0;
  ws.neighbours.clear();
  // The exact path (double, GPD's arithmetic) for one point within the radius.
  auto exact = [&](uint32_t i, float d2) {
    double hx, hy, hz;
    st.to_hand(X[i], Y[i], Z[i], hx, hy, hz);
    in_closing += st.in_closing(hx, hy, hz);
    if (!st.in_cuboid(hx, hy, hz)) return;
    in_cuboid += W[i];
    add_point<NP, HEIGHT>(st, A, hx, hy, hz, d2, i, W[i], cloud.input_index());
  };
  // A float pre-filter, four points at a time (SSE2), passes every point
  // within 10 um of the union of the cuboid and the closing region; float
  // rounding is below 1e-7 m here, so no point the exact test keeps is lost.
  const double eps = 1e-5;
  const double blo[3] = {std::min(st.x0, st.cb) - eps, std::min(st.y0, st.cc - st.chalf) - eps,
                         std::min(st.z0, -st.chh) - eps};
  const double bhi[3] = {std::max(st.x1, st.ct) + eps, std::max(st.y1, st.cc + st.chalf) + eps,
                         std::max(st.z1, st.chh) + eps};
  __m128 r[3][3], vlo[3], vhi[3];
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) r[k][j] = _mm_set1_ps(static_cast<float>(st.R[k][j]));
    vlo[k] = _mm_set1_ps(static_cast<float>(blo[k]));
    vhi[k] = _mm_set1_ps(static_cast<float>(bhi[k]));
  }
  const __m128 sx = _mm_set1_ps(st.sf[0]), sy = _mm_set1_ps(st.sf[1]), sz = _mm_set1_ps(st.sf[2]);
  const __m128 r2 = _mm_set1_ps(st.radius2);
  const FastSetup fs(st);
  const int S = st.size;
  __m128 flo[3], fhi[3], fclo[3], fchi[3], fk[3];
  for (int k = 0; k < 3; ++k) {
    flo[k] = _mm_set1_ps(fs.lo[k]);
    fhi[k] = _mm_set1_ps(fs.hi[k]);
    fclo[k] = _mm_set1_ps(fs.clo[k]);
    fchi[k] = _mm_set1_ps(fs.chi[k]);
    fk[k] = _mm_set1_ps(fs.k[k]);
  }
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128 fm = _mm_set1_ps(1e-6f), ffm = _mm_set1_ps(2e-4f), ffm1 = _mm_set1_ps(1.f - 2e-4f);
  const __m128 zero = _mm_setzero_ps();
  auto scalar = [&](uint32_t i) {
    // PCL's radius search: float squared distance, strictly below r^2.
    const float dx = X[i] - st.sf[0], dy = Y[i] - st.sf[1], dz = Z[i] - st.sf[2];
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (!(d2 < st.radius2)) return;
    if (SHADOW) {
      ws.neighbours.push_back(i);
      csum[0] += W[i] * double(X[i]);
      csum[1] += W[i] * double(Y[i]);
      csum[2] += W[i] * double(Z[i]);
      cw += W[i];
    }
    exact(i, d2);
  };
  auto span = [&](uint32_t begin, uint32_t end) {
    uint32_t i = begin;
    for (; i + 4 <= end; i += 4) {
      const __m128 dx = _mm_sub_ps(_mm_loadu_ps(X + i), sx);
      const __m128 dy = _mm_sub_ps(_mm_loadu_ps(Y + i), sy);
      const __m128 dz = _mm_sub_ps(_mm_loadu_ps(Z + i), sz);
      const __m128 d2 =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
      const __m128 in_r = _mm_cmplt_ps(d2, r2);
      int mr = _mm_movemask_ps(in_r);
      if (!mr) continue;
      __m128 in_b = in_r;
      __m128 hv[3];
      for (int k = 0; k < 3; ++k) {
        hv[k] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r[k][0], dx), _mm_mul_ps(r[k][1], dy)),
                           _mm_mul_ps(r[k][2], dz));
        in_b =
            _mm_and_ps(in_b, _mm_and_ps(_mm_cmpgt_ps(hv[k], vlo[k]), _mm_cmplt_ps(hv[k], vhi[k])));
      }
      int mb = _mm_movemask_ps(in_b);
      alignas(16) float d2s[4];
      _mm_store_ps(d2s, d2);
      if (SHADOW) {
        while (mr) {
          const int l = __builtin_ctz(mr);
          mr &= mr - 1;
          const uint32_t j = i + l;
          ws.neighbours.push_back(j);
          csum[0] += W[j] * double(X[j]);
          csum[1] += W[j] * double(Y[j]);
          csum[2] += W[j] * double(Z[j]);
          cw += W[j];
        }
      }
      if (!mb) continue;
      // Fast path, four lanes: faces and cell borders decided in float where
      // rounding cannot matter (see fast_point); other lanes take the exact path.
      __m128 near = _mm_setzero_ps(), inside = in_b, closing = in_b;
      __m128i cells[3];
      for (int k = 0; k < 3; ++k) {
        const __m128 a = _mm_sub_ps(hv[k], flo[k]), b = _mm_sub_ps(fhi[k], hv[k]);
        const __m128 ca = _mm_sub_ps(hv[k], fclo[k]), cb = _mm_sub_ps(fchi[k], hv[k]);
        near = _mm_or_ps(near, _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(_mm_and_ps(a, abs_mask), fm),
                                                   _mm_cmplt_ps(_mm_and_ps(b, abs_mask), fm)),
                                         _mm_or_ps(_mm_cmplt_ps(_mm_and_ps(ca, abs_mask), fm),
                                                   _mm_cmplt_ps(_mm_and_ps(cb, abs_mask), fm))));
        inside = _mm_and_ps(inside, _mm_and_ps(_mm_cmpgt_ps(a, zero), _mm_cmpgt_ps(b, zero)));
        closing = _mm_and_ps(closing, _mm_and_ps(_mm_cmpgt_ps(ca, zero), _mm_cmpgt_ps(cb, zero)));
        if (k < 2 || NP == 3) {
          const __m128 f = _mm_mul_ps(a, fk[k]);
          cells[k] = _mm_cvttps_epi32(f);
          const __m128 fr = _mm_sub_ps(f, _mm_cvtepi32_ps(cells[k]));
          near = _mm_or_ps(
              near, _mm_and_ps(inside, _mm_or_ps(_mm_cmplt_ps(fr, ffm), _mm_cmpgt_ps(fr, ffm1))));
        }
      }
      const int m_near = _mm_movemask_ps(near) & mb;
      const int m_inside = _mm_movemask_ps(inside) & mb & ~m_near;
      // A table, not __builtin_popcount (a libgcc call on baseline x86-64).
      static constexpr uint8_t kBits4[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
      in_closing += kBits4[_mm_movemask_ps(closing) & mb & ~m_near];
      for (int mm = m_near; mm; mm &= mm - 1) exact(i + __builtin_ctz(mm), d2s[__builtin_ctz(mm)]);
      if (!m_inside) continue;
      alignas(16) int32_t cs[3][4];
      alignas(16) float hs[3][4];
      for (int k = 0; k < 3; ++k) {
        if (k < 2 || NP == 3) _mm_store_si128(reinterpret_cast<__m128i*>(cs[k]), cells[k]);
        if (HEIGHT) _mm_store_ps(hs[k], _mm_sub_ps(hv[k], flo[k]));
      }
      for (int mm = m_inside; mm; mm &= mm - 1) {
        const int l = __builtin_ctz(mm);
        const int c0 = std::min(cs[0][l], S - 1), c1 = std::min(cs[1][l], S - 1);
        const int c2 = NP == 3 ? std::min(cs[2][l], S - 1) : 0;
        int cell[3];
        projection_cells(S, c0, c1, c2, cell);
        double pv[3] = {0, 0, 0};
        if (HEIGHT) {
          pv[0] = double(hs[2][l]) * st.iu2;
          pv[1] = double(hs[0][l]) * st.iu0;
          pv[2] = double(hs[1][l]) * st.iu1;
        }
        in_cuboid += W[i + l];
        update_cells<NP, HEIGHT>(A, cell, pv, d2s[l], i + l, W[i + l], cloud.input_index());
      }
    }
    for (; i < end; ++i) scalar(i);
  };
  if (SHADOW) {
    cloud.for_each_span(lo, hi, span);
  } else {
    // The same pre-filter and fast path as `span`, in the widest vectors of
    // the CPU (point_scan_kernels: the same events in the same order), then
    // the accumulation here.
    ScanSetup ss;
    ss.x = X;
    ss.y = Y;
    ss.z = Z;
    for (int k = 0; k < 3; ++k) {
      ss.s[k] = st.sf[k];
      for (int j = 0; j < 3; ++j) ss.R[k][j] = static_cast<float>(st.R[k][j]);
      ss.blo[k] = static_cast<float>(blo[k]);
      ss.bhi[k] = static_cast<float>(bhi[k]);
      ss.lo[k] = fs.lo[k];
      ss.hi[k] = fs.hi[k];
      ss.clo[k] = fs.clo[k];
      ss.chi[k] = fs.chi[k];
      ss.k[k] = fs.k[k];
    }
    ss.r2 = st.radius2;
    ss.cell_axes = NP == 3 ? 3 : 2;
    static const PointScanKernels& kern = point_scan_kernels();
    ScanEvents ev = thread_scan_events();
    uint64_t fast_closing = 0;
    const uint32_t* input_index = cloud.input_index();
    // Ranges are collected and scanned kScanChunk points at a time.
    ScanRange ranges[kScanRanges];
    int nranges = 0;
    uint32_t queued = 0;
    auto flush = [&]() {
      const int n = kern.scan(ss, ranges, nranges, ev, fast_closing);
      nranges = 0;
      queued = 0;
      for (int e = 0; e < n; ++e) {
        const uint32_t j = ev.index[e];
        if (ev.kind[e] == kScanExact) {
          exact(j, ev.d2[e]);
          continue;
        }
        const int c0 = std::min(ev.c[0][e], S - 1), c1 = std::min(ev.c[1][e], S - 1);
        const int c2 = NP == 3 ? std::min(ev.c[2][e], S - 1) : 0;
        int cell[3];
        projection_cells(S, c0, c1, c2, cell);
        double pv[3] = {0, 0, 0};
        if (HEIGHT) {
          pv[0] = double(ev.h[2][e]) * st.iu2;
          pv[1] = double(ev.h[0][e]) * st.iu0;
          pv[2] = double(ev.h[1][e]) * st.iu1;
        }
        in_cuboid += W[j];
        update_cells<NP, HEIGHT>(A, cell, pv, ev.d2[e], j, W[j], input_index);
      }
    };
    auto scan_span = [&](uint32_t begin, uint32_t end) {
      // The last n % 4 points took the exact path in the original loop; that
      // only changes bits through the height values (the fast cells and
      // closing tests are exact), so without heights they take the fast one.
      const uint32_t tail = HEIGHT ? begin + ((end - begin) & ~3u) : end;
      for (uint32_t c = begin; c < end;) {
        // Pieces start at multiples of four from the span's start.
        const uint32_t room = (kScanChunk - queued) & ~3u;
        if (room == 0 || nranges == kScanRanges) {
          flush();
          continue;
        }
        const uint32_t ce = std::min<uint32_t>(end, c + room);
        ranges[nranges++] = ScanRange{c, ce, tail};
        queued += ce - c;
        c = ce;
      }
    };
    // Only grid cells that can meet the (grown) cuboid/closing box.
    cloud.for_each_span_in_box(st.R, st.s, blo, bhi, lo, hi, scan_span);
    if (nranges) flush();
    in_closing += fast_closing;
  }
  empty = in_closing == 0;
  points += in_cuboid;
  if (SHADOW && !empty && cw > 0) {
    const double centroid[3] = {csum[0] / cw, csum[1] / cw, csum[2] / cw};
    occluded += add_occlusion(job, st, ws, centroid);
  }
  for (int p = 0; p < NP; ++p) finish_projection(job, st, ws, A, p, out, empty);
  if (empty)
    std::memset(out, 0,
                sizeof(float) * static_cast<size_t>(st.size) * st.size * job.layout->channels);
}

}  // namespace

namespace {

// The calling thread's workspace, kept between calls (the pool's threads
// live as long as the pool) and set up again when the image kind changes.
Workspace& thread_workspace(const Layout& layout, int S, int realizations) {
  struct Cached {
    Workspace ws;
    int channels = -1, size = -1, realizations = -1;
  };
  thread_local Cached cache;
  const int R = layout.shadow ? realizations : 0;
  if (cache.channels != layout.channels || cache.size != S || cache.realizations != R) {
    Workspace& w = cache.ws;
    w = Workspace();
    for (int p = 0; p < layout.projections; ++p) w.proj[p].init(S * S, R);
    w.planes.assign(static_cast<size_t>(S + 2) * (S + 2) * 5, 0.f);
    w.images.assign(static_cast<size_t>(S) * S * R, 0.f);
    w.row_of.resize(S * S);
    w.col_of.resize(S * S);
    w.pad_of.resize(S * S);
    for (int c = 0; c < S * S; ++c) {
      w.row_of[c] = c / S;
      w.col_of[c] = c % S;
      w.pad_of[c] = (c / S + 1) * (S + 2) + c % S + 1;
    }
    cache.channels = layout.channels;
    cache.size = S;
    cache.realizations = R;
  }
  return cache.ws;
}

}  // namespace

GraspEncodeStats GraspImageEncoder::encode(const EncoderCloud& cloud,
                                           const std::vector<HandFrame>& frames, Tensor& batch,
                                           ThreadPool& pool, std::vector<cv::Mat>* images) const {
  const int C = channels(), S = image_.image_size;
  const int N = static_cast<int>(frames.size());
  const Shape want = {N, C, S, S};
  if (batch.shape() != want)
    throw Error("grasp images: batch tensor has shape " + shape_to_string(batch.shape()) +
                ", expected " + shape_to_string(want));
  for (int n = 0; n < N; ++n) {
    try {
      frames[n].validate();
    } catch (const Error& e) {
      throw Error("grasp images: candidate " + std::to_string(n) + ": " + e.what());
    }
  }
  const Layout layout = layout_of(kind_);
  Job job{&cloud,
          &layout,
          &image_,
          &hand_,
          neighbourhood_radius(),
          occlusion_.voxel_size,
          occlusion_.steps > 0 ? occlusion_.steps
                               : std::max(1, static_cast<int>(std::floor(neighbourhood_radius() /
                                                                         occlusion_.voxel_size))),
          occlusion_.realizations};
  const int threads = pool.size();
  std::vector<size_t> points(threads, 0), occluded(threads, 0);
  GraspEncodeStats stats;
  stats.candidates = frames.size();
  stats.empty.assign(frames.size(), 0);
  pool.parallel_for(N, [&](int n, int t) {
    Workspace& w = thread_workspace(layout, S, job.realizations);
    bool empty = false;
    float* out = batch.item(n);
    switch (kind_) {
      case GraspImageKind::Gpd15:
        encode_one<3, true, true>(job, frames[n], w, out, empty, points[t], occluded[t]);
        break;
      case GraspImageKind::Gpd12:
        encode_one<3, true, false>(job, frames[n], w, out, empty, points[t], occluded[t]);
        break;
      case GraspImageKind::Gpd3:
        encode_one<1, false, false>(job, frames[n], w, out, empty, points[t], occluded[t]);
        break;
      case GraspImageKind::Qd4:
        encode_one<1, true, false>(job, frames[n], w, out, empty, points[t], occluded[t]);
        break;
    }
    stats.empty[n] = empty;
  });
  for (int t = 0; t < threads; ++t) {
    stats.points_in_cuboids += points[t];
    stats.occlusion_points += occluded[t];
  }
  for (uint8_t e : stats.empty) stats.empty_candidates += e;
  if (images) {
    images->resize(frames.size());
    for (int n = 0; n < N; ++n) (*images)[n] = tensor_item_to_mat(batch, n);
  }
  return stats;
}

GraspEncodeStats GraspImageEncoder::encode(const EncoderCloud& cloud,
                                           const std::vector<HandFrame>& frames, Tensor& batch,
                                           int threads, std::vector<cv::Mat>* images) const {
  if (threads < 1) throw Error("grasp images: threads must be >= 1");
  ThreadPool pool(threads);
  return encode(cloud, frames, batch, pool, images);
}

cv::Mat tensor_item_to_mat(const Tensor& batch, int n) {
  if (batch.rank() != 4 || n < 0 || n >= batch.dim(0))
    throw Error("tensor_item_to_mat: need an NCHW tensor and a valid item index");
  const int C = batch.dim(1), H = batch.dim(2), W = batch.dim(3);
  if (C < 1 || C > CV_CN_MAX) throw Error("tensor_item_to_mat: unsupported channel count");
  cv::Mat m(H, W, CV_8UC(C));
  const float* src = batch.item(n);
  for (int r = 0; r < H; ++r) {
    uint8_t* row = m.ptr<uint8_t>(r);
    for (int c = 0; c < W; ++c)
      for (int ch = 0; ch < C; ++ch) {
        const float v = src[(static_cast<size_t>(ch) * H + r) * W + c];
        row[c * C + ch] = static_cast<uint8_t>(std::min(255.f, std::max(0.f, std::nearbyint(v))));
      }
  }
  return m;
}

}  // namespace dome
