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

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"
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

template <int NP, bool HEIGHT>
inline void add_point(const Setup& st, Workspace& ws, double hx, double hy, double hz, float d2,
                      uint32_t index, uint32_t w, const uint32_t* input_index) {
  const int S = st.size;
  const double e0 = hx - st.x0, e1 = hy - st.y0, e2 = hz - st.z0;
  const int c0 = cell_of(e0, st.sx, st.k0, st.cell, S);
  const int c1 = cell_of(e1, st.sy, st.k1, st.cell, S);
  int c2 = 0;
  if (NP == 3) c2 = cell_of(e2, st.sz, st.k2, st.cell, S);
  int cell[3] = {(S - 1 - c0) * S + c1, 0, 0};
  double value[3] = {e2 * st.iu2, 0, 0};
  if (NP == 3) {
    cell[1] = (S - 1 - c2) * S + c1;
    cell[2] = (S - 1 - c2) * S + c0;
    value[1] = e0 * st.iu0;
    value[2] = e1 * st.iu1;
  }
  for (int p = 0; p < NP; ++p) {
    Projection& pr = ws.proj[p];
    const int c = cell[p];
    if (pr.count[c] == 0) pr.touched.push_back(c);
    pr.count[c] += w;
    if (HEIGHT) pr.hsum[c] += w * value[p];
    // Farthest wins; at equal distance the later input point (PCL's order).
    if (d2 > pr.best[c] || (d2 == pr.best[c] && input_index[index] > input_index[pr.win[c]])) {
      pr.best[c] = d2;
      pr.win[c] = index;
    }
  }
}

// Fills the padded planes from the touched cells, dilates into the output,
// scales, and resets the cells it used.
void finish_projection(const Job& job, const Setup& st, Workspace& ws, int p, float* out,
                       bool zero) {
  const Layout& L = *job.layout;
  const int S = st.size, P = S + 2, pixels = S * S;
  const size_t plane = static_cast<size_t>(P) * P;
  float* np[3] = {ws.planes.data(), ws.planes.data() + plane, ws.planes.data() + 2 * plane};
  float* hp = ws.planes.data() + 3 * plane;
  float* sp = ws.planes.data() + 4 * plane;
  Projection& pr = ws.proj[p];
  const EncoderCloud& cloud = *job.cloud;
  auto pad = [&](int cell) { return (cell / S + 1) * P + cell % S + 1; };
  auto channel = [&](int ch) { return out + static_cast<size_t>(ch) * pixels; };

  if (!zero) {
    for (int cell : pr.touched) {
      const uint32_t i = pr.win[cell];
      const double n[3] = {cloud.nx()[i], cloud.ny()[i], cloud.nz()[i]};
      const int q = pad(cell);
      for (int k = 0; k < 3; ++k)
        np[k][q] = static_cast<float>(
            std::fabs(st.R[k][0] * n[0] + st.R[k][1] * n[1] + st.R[k][2] * n[2]));
      if (L.height) hp[q] = 1.f - static_cast<float>(pr.hsum[cell] / pr.count[cell]);
    }
    float* nch[3];
    for (int k = 0; k < 3; ++k) {
      nch[k] = channel(L.normal_ch[p] + k);
      image_ops::dilate3x3(np[k], S, nch[k]);
    }
    image_ops::minmax_to_255(nch, 3, pixels);
    if (L.height) {
      float* hch = channel(L.height_ch[p]);
      image_ops::dilate3x3(hp, S, hch);
      image_ops::minmax_to_255(&hch, 1, pixels);
    }
    if (L.shadow) finish_occlusion(job, st, ws, p, sp, channel(L.shadow_ch[p]), false);
  }
  for (int cell : pr.touched) {
    const int q = pad(cell);
    np[0][q] = np[1][q] = np[2][q] = hp[q] = 0.f;
    pr.best[cell] = -1.f;
    pr.count[cell] = 0;
    pr.hsum[cell] = 0.0;
  }
  pr.touched.clear();
  if (zero && L.shadow) finish_occlusion(job, st, ws, p, sp, nullptr, true);
}

template <int NP, bool HEIGHT, bool SHADOW>
void encode_one(const Job& job, const HandFrame& f, Workspace& ws, float* out, bool& empty,
                size_t& points, size_t& occluded) {
  const EncoderCloud& cloud = *job.cloud;
  const Setup st = make_setup(job, f);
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
  cloud.for_each_span(lo, hi, [&](uint32_t begin, uint32_t end) {
    for (uint32_t i = begin; i < end; ++i) {
      // PCL's radius search: float squared distance, strictly below r^2.
      const float dx = X[i] - st.sf[0], dy = Y[i] - st.sf[1], dz = Z[i] - st.sf[2];
      const float d2 = dx * dx + dy * dy + dz * dz;
      if (!(d2 < st.radius2)) continue;
      const double px = X[i], py = Y[i], pz = Z[i];
      if (SHADOW) {
        ws.neighbours.push_back(i);
        csum[0] += W[i] * px;
        csum[1] += W[i] * py;
        csum[2] += W[i] * pz;
        cw += W[i];
      }
      double hx, hy, hz;
      st.to_hand(px, py, pz, hx, hy, hz);
      in_closing += st.in_closing(hx, hy, hz);
      if (!st.in_cuboid(hx, hy, hz)) continue;
      in_cuboid += W[i];
      add_point<NP, HEIGHT>(st, ws, hx, hy, hz, d2, i, W[i], cloud.input_index());
    }
  });
  empty = in_closing == 0;
  points += in_cuboid;
  if (SHADOW && !empty && cw > 0) {
    const double centroid[3] = {csum[0] / cw, csum[1] / cw, csum[2] / cw};
    occluded += add_occlusion(job, st, ws, centroid);
  }
  for (int p = 0; p < NP; ++p) finish_projection(job, st, ws, p, out, empty);
  if (empty)
    std::memset(out, 0,
                sizeof(float) * static_cast<size_t>(st.size) * st.size * job.layout->channels);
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
  std::vector<Workspace> ws(threads);
  std::vector<size_t> points(threads, 0), occluded(threads, 0);
  GraspEncodeStats stats;
  stats.candidates = frames.size();
  stats.empty.assign(frames.size(), 0);
  std::vector<uint8_t> ready(threads, 0);
  pool.parallel_for(N, [&](int n, int t) {
    Workspace& w = ws[t];
    if (!ready[t]) {
      const int realizations = layout.shadow ? job.realizations : 0;
      for (int p = 0; p < layout.projections; ++p) w.proj[p].init(S * S, realizations);
      w.planes.assign(static_cast<size_t>(S + 2) * (S + 2) * 5, 0.f);
      w.images.assign(static_cast<size_t>(S) * S * realizations, 0.f);
      ready[t] = 1;
    }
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
