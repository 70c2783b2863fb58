// The fast grasp-image encoder. Per candidate: one pass over the points of the
// grid rows that overlap the candidate's cuboid (15ch: the whole GPD
// neighbourhood, which also casts the occlusion), accumulating per cell what
// GPD's running formulas end up with:
//  * normals: GPD's update v += (m - v) / |v| leaves (to float rounding) the
//    last point's m in its neighbourhood order, which is increasing distance
//    from the sample, so each cell keeps the farthest point (float squared
//    distance, as PCL's radius search sorts them);
//  * height map and occlusion: per-cell means (the height sums in double, in
//    the point-scan kernel's event order, the same on every ISA; the
//    occlusion's in exact fixed point).
// The point pass is the per-ISA kernel of point_scan_kernels.hpp; the loop
// here is only the per-cell scatter. Then GPD's dilation and min-max scaling
// (image_ops). docs/encoders.md.
#include "dome/encoders/grasp_image.hpp"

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
      a.cells[p].assign(cells, CellAcc{});
      a.keys[p].assign(cells, 0);
      a.touched[p].assign(cells, 0);
      a.ntouched[p] = 0;
    }
  return a;
}

// Projection p's scatter update for the events [0, n): per cell the largest
// key and (HEIGHT) the sums of weights and of weight * value. Branch-free:
// every event writes its cell into the touched list, which only advances
// when the cell was untouched; keys have bit 63 set, so an untouched cell is
// the one whose key is 0.
template <bool HEIGHT>
void update_projection(CellAcc* __restrict acc, uint64_t* __restrict keys, int* __restrict touched,
                       int& ntouched, const int32_t* __restrict cell,
                       const uint64_t* __restrict key, const uint32_t* __restrict weight,
                       const double* __restrict value, int n) {
  int nt = ntouched;
  auto one = [&](int e) {
    const int c = cell[e];
    const uint64_t k = key[e];
    touched[nt] = c;
    if (HEIGHT) {
      CellAcc& a = acc[c];
      const uint64_t old = a.key;
      nt += old == 0;
      a.count += weight[e];
      a.hsum += value[e];
      a.key = k > old ? k : old;
    } else {
      const uint64_t old = keys[c];
      nt += old == 0;
      keys[c] = k > old ? k : old;
    }
  };
  // The two halves of the buffer interleaved: points next to each other in
  // scan order often share a cell, and updates of one cell back to back wait
  // for each other through memory. (Counts and keys do not depend on the
  // order; the height sums are double sums of a few values.)
  const int h = n / 2;
  for (int e = 0; e < h; ++e) {
    one(e);
    one(e + h);
  }
  if (n & 1) one(n - 1);
  ntouched = nt;
}

// Cells of the three projections from the three cell indices.
inline void projection_cells(int S, int c0, int c1, int c2, int cell[3]) {
  cell[0] = (S - 1 - c0) * S + c1;
  cell[1] = (S - 1 - c2) * S + c1;
  cell[2] = (S - 1 - c2) * S + c0;
}

// The point-scan events of one buffer-full, per thread: kScanChunk points
// (at most kScanRanges ranges) a call, + 16 entries for whole-vector stores.
// Ranges less than kScanMergeGap points apart are scanned as one (the points
// between them give no event: see encode_one), which the capacity allows for.
constexpr uint32_t kScanChunk = 1024;
constexpr int kScanRanges = 256;
constexpr uint32_t kScanMergeGap = 16;

ScanEvents thread_scan_events() {
  struct Buffers {
    std::vector<uint32_t> index, weight, exact, neighbour;
    std::vector<int32_t> cell[3];
    std::vector<uint64_t> key;
    std::vector<double> height[3];
    std::vector<float> exact_d2;
    Buffers() {
      const size_t n = kScanChunk + kScanRanges * kScanMergeGap + 16;
      for (auto* v : {&index, &weight, &exact, &neighbour}) v->resize(n);
      for (int p = 0; p < 3; ++p) {
        cell[p].resize(n);
        height[p].resize(n);
      }
      key.resize(n);
      exact_d2.resize(n);
    }
  };
  thread_local Buffers b;
  ScanEvents ev;
  ev.index = b.index.data();
  ev.weight = b.weight.data();
  ev.key = b.key.data();
  for (int p = 0; p < 3; ++p) {
    ev.cell[p] = b.cell[p].data();
    ev.height[p] = b.height[p].data();
  }
  ev.exact = b.exact.data();
  ev.exact_d2 = b.exact_d2.data();
  ev.neighbour = b.neighbour.data();
  return ev;
}

// same_sample (15ch): f has the sample of the candidate encoded just before
// with this workspace, so ws.neighbours (and the centroid, the occluded
// voxels) are already those of f: only the cuboid and closing region are
// scanned. `set`: f's hand set (15ch).
template <int NP, bool HEIGHT, bool SHADOW>
void encode_one(const Job& job, const HandFrame& f, Workspace& ws, float* out, bool& empty,
                size_t& points, size_t& occluded, bool same_sample = false,
                const HandSetFrames& set = {nullptr, 0}) {
  const EncoderCloud& cloud = *job.cloud;
  const Setup st = make_setup(job, f);
  const int S = st.size;
  Accum& A = thread_accum(S * S);
  const bool whole_neighbourhood = SHADOW && !same_sample;
  Eigen::Vector3d lo, hi;
  if (whole_neighbourhood) {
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
  const uint32_t* input_index = cloud.input_index();
  size_t in_closing = 0, in_cuboid = 0;
  if (whole_neighbourhood) {
    ws.neighbours.clear();
    ws.centroid_ok = ws.occ_ok = ws.occ_per_candidate = false;
  }
  // The kernel's float pre-filter passes every point within 10 um of the
  // union of the cuboid and the closing region; float rounding is below
  // 1e-7 m here, so no point the exact test keeps is lost. Float hand
  // coordinates have errors below 1e-7 m: a face or cell border closer than
  // 1e-6 m / 2e-4 cell sends the point to the exact path, so the fast cells
  // are exactly GPD's (the height values differ from the double ones by
  // ~1e-7 relative).
  const double eps = 1e-5;
  const double blo[3] = {std::min(st.x0, st.cb) - eps, std::min(st.y0, st.cc - st.chalf) - eps,
                         std::min(st.z0, -st.chh) - eps};
  const double bhi[3] = {std::max(st.x1, st.ct) + eps, std::max(st.y1, st.cc + st.chalf) + eps,
                         std::max(st.z1, st.chh) + eps};
  ScanSetup ss;
  ss.x = X;
  ss.y = Y;
  ss.z = Z;
  ss.weight = W;
  ss.input_index = input_index;
  {
    const double l[3] = {st.x0, st.y0, st.z0}, h[3] = {st.x1, st.y1, st.z1};
    const double cl[3] = {st.cb, st.cc - st.chalf, -st.chh},
                 ch[3] = {st.ct, st.cc + st.chalf, st.chh};
    const double kk[3] = {st.k0, st.k1, st.k2}, iu[3] = {st.iu0, st.iu1, st.iu2};
    for (int k = 0; k < 3; ++k) {
      ss.s[k] = st.sf[k];
      for (int j = 0; j < 3; ++j) ss.R[k][j] = static_cast<float>(st.R[k][j]);
      ss.blo[k] = static_cast<float>(blo[k]);
      ss.bhi[k] = static_cast<float>(bhi[k]);
      ss.lo[k] = static_cast<float>(l[k]);
      ss.hi[k] = static_cast<float>(h[k]);
      ss.clo[k] = static_cast<float>(cl[k]);
      ss.chi[k] = static_cast<float>(ch[k]);
      ss.k[k] = static_cast<float>(kk[k]);
      ss.iu[k] = iu[k];
    }
  }
  ss.r2 = st.radius2;
  ss.size = S;
  ss.projections = NP;
  ss.heights = HEIGHT;
  ss.neighbours = whole_neighbourhood;
  static const PointScanKernels& kern = point_scan_kernels();
  const ScanEvents ev = thread_scan_events();
  // Ranges are collected and scanned kScanChunk points (kScanRanges spans)
  // at a time. Within a call, spans (in increasing point order) less than
  // kScanMergeGap points apart are merged into one range: fewer part-filled
  // vectors. The points in between are outside the grown box of the spans'
  // selection, which the kernel's float tests only pass within rounding of
  // a face, as Exact events that the double tests below reject: no event is
  // added and the calls (their points and order) are the same.
  ScanRange ranges[kScanRanges];
  int nranges = 0, nspans = 0;
  uint32_t queued = 0;
  const bool merge = !whole_neighbourhood;  // (the neighbours' list would change)
  auto flush = [&]() {
    const ScanCounts r = kern.scan(ss, ranges, nranges, ev);
    nranges = nspans = 0;
    queued = 0;
    in_closing += r.closing;
    if (whole_neighbourhood)
      ws.neighbours.insert(ws.neighbours.end(), ev.neighbour, ev.neighbour + r.neighbours);
    // The exact path (double, GPD's arithmetic): the kept points are
    // appended to the Fast events.
    int n = r.fast;
    for (int e = 0; e < r.exact; ++e) {
      const uint32_t j = ev.exact[e];
      double hx, hy, hz;
      st.to_hand(X[j], Y[j], Z[j], hx, hy, hz);
      in_closing += st.in_closing(hx, hy, hz);
      if (!st.in_cuboid(hx, hy, hz)) continue;
      const double e0 = hx - st.x0, e1 = hy - st.y0, e2 = hz - st.z0;
      const int c0 = cell_of(e0, st.sx, st.k0, st.cell, S);
      const int c1 = cell_of(e1, st.sy, st.k1, st.cell, S);
      const int c2 = NP == 3 ? cell_of(e2, st.sz, st.k2, st.cell, S) : 0;
      int cell[3];
      projection_cells(S, c0, c1, c2, cell);
      const double value[3] = {e2 * st.iu2, e0 * st.iu0, e1 * st.iu1};
      uint32_t bits;
      std::memcpy(&bits, &ev.exact_d2[e], sizeof bits);
      const uint32_t w = W[j];
      ev.index[n] = j;
      ev.weight[n] = w;
      ev.key[n] = kScanKeyBit | static_cast<uint64_t>(bits) << 32 | input_index[j];
      for (int p = 0; p < NP; ++p) {
        ev.cell[p][n] = cell[p];
        if (HEIGHT) ev.height[p][n] = w * value[p];
      }
      ++n;
    }
    for (int e = 0; e < n; ++e) in_cuboid += ev.weight[e];
    for (int p = 0; p < NP; ++p)
      update_projection<HEIGHT>(A.cells[p].data(), A.keys[p].data(), A.touched[p].data(),
                                A.ntouched[p], ev.cell[p], ev.key, ev.weight, ev.height[p], n);
  };
  auto scan_span = [&](uint32_t begin, uint32_t end) {
    for (uint32_t c = begin; c < end;) {
      if (queued == kScanChunk || nspans == kScanRanges) {
        flush();
        continue;
      }
      const uint32_t ce = std::min<uint32_t>(end, c + (kScanChunk - queued));
      ScanRange* last = nranges ? &ranges[nranges - 1] : nullptr;
      if (merge && last && c >= last->end && c - last->end < kScanMergeGap)
        last->end = ce;
      else
        ranges[nranges++] = ScanRange{c, ce};
      ++nspans;
      queued += ce - c;
      c = ce;
    }
  };
  if (whole_neighbourhood)
    cloud.for_each_span(lo, hi, scan_span);
  else  // only grid cells that can meet the (grown) cuboid/closing box
    cloud.for_each_span_in_box(st.R, st.s, blo, bhi, lo, hi, scan_span);
  if (nranges) flush();
  empty = in_closing == 0;
  points += in_cuboid;
  if (SHADOW && !empty) {
    if (!ws.centroid_ok) {
      // The neighbourhood's centroid, summed in point order.
      double csum[3] = {0, 0, 0}, cw = 0;
      for (const uint32_t i : ws.neighbours) {
        csum[0] += W[i] * double(X[i]);
        csum[1] += W[i] * double(Y[i]);
        csum[2] += W[i] * double(Z[i]);
        cw += W[i];
      }
      ws.centroid_ok = true;
      ws.has_centroid = cw > 0;  // no weight: no direction, nothing occluded
      for (int k = 0; k < 3 && ws.has_centroid; ++k) ws.centroid[k] = csum[k] / cw;
    }
    if (ws.has_centroid) occluded += add_occlusion(job, st, ws, ws.centroid, set);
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
    // The end of a projection (grasp_image_finish.cpp, occlusion_finish.cpp):
    // per-cell lists with 64 entries of slack for whole-vector stores, the
    // 8-bit planes (kept all zero between uses) and images.
    const size_t cap = static_cast<size_t>(S) * S + 64;
    for (auto* v : {&w.fin_win, &w.fin_count, &w.fin_packed, &w.image32}) v->resize(cap);
    w.fin_pos.resize(cap);
    for (auto& v : w.fin_val) v.resize(cap);
    w.fin_hsum.resize(cap);
    w.plane32.assign(image_ops::kPackedPlaneWords, 0);
    w.plane8.assign(image_ops::kU8PlaneBytes, 0);
    w.occlusion8.resize(cap * (R + 1));  // the realizations + their median
    if (R > 0) w.images.assign(static_cast<size_t>(S) * S, 0.f);
    // Cell places in padded planes: rows of 64 pixels (the packed plane's)
    // up to kMaxU8Size; wider images (float path only) get rows of the next
    // power of two.
    w.pos_bits = 6;
    while ((1 << w.pos_bits) < S + 2) ++w.pos_bits;
    w.pos_of.resize(S * S);
    for (int c = 0; c < S * S; ++c) w.pos_of[c] = (c / S + 1) << w.pos_bits | (c % S + 1);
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
  // 15ch: one task per hand set (a run of candidates with the same sample),
  // which share the neighbourhood and its centroid, as in GPD; the images do
  // not depend on it. One task per candidate for the other kinds.
  std::vector<int> first;  // task k = candidates first[k] .. first[k + 1] - 1
  for (int n = 0; n < N; ++n)
    if (n == 0 || kind_ != GraspImageKind::Gpd15 || frames[n].sample != frames[n - 1].sample)
      first.push_back(n);
  first.push_back(N);
  pool.parallel_for(static_cast<int>(first.size()) - 1, [&](int task, int t) {
    // One workspace for the whole hand set: the later candidates read what
    // the first left in it.
    Workspace& w = thread_workspace(layout, S, job.realizations);
    for (int n = first[task]; n < first[task + 1]; ++n) {
      bool empty = false;
      float* out = batch.item(n);
      switch (kind_) {
        case GraspImageKind::Gpd15:
          encode_one<3, true, true>(job, frames[n], w, out, empty, points[t], occluded[t],
                                    n > first[task],
                                    {frames.data() + first[task], first[task + 1] - first[task]});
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
    }
    image_ops::store_fence();  // the images' streaming stores, before the pool's handover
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
