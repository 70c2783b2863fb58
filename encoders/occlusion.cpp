// The occlusion ("shadow") channels of the 15-channel image, deterministic.
//
// GPD: per hand set, a direction d from the camera to the neighbourhood's
// centroid; for every neighbourhood point p, 33 random positions p + U * L * d
// (U uniform in [0, 1], L = shadow length 0.10 m) are put into 3 mm voxels
// (integer index trunc(q / 3 mm)), duplicates dropped; each voxel becomes its
// low corner plus a random N(0, 1) * 0.9 mm shift along (1, 1, 1); the points
// in the cuboid are drawn as "max mean - mean" images.
//
// Dome: the same voxels at evenly spaced U = (k + 0.5) / K instead of random
// ones, and the per-pixel median of R images (default 3) whose corner shifts
// come from a fixed table of normal quantiles indexed by a hash of the voxel
// index (the top 6 of 10 bits of it per image). The median of a few realizations is closer
// to any one GPD run than two GPD runs are to each other (docs/encoders.md has
// the figures); the hash makes it independent of threads and call order.
//
// Per-cell means are exact integer sums (a count and a fixed-point value sum
// packed in one 64-bit word), so they do not depend on the order in which the
// voxels are visited.
#include <array>
#include <cstring>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome {
namespace grasp_detail {

namespace {

constexpr double kSqrt3 = 1.7320508075688772;
constexpr double kJitter = 0.3;  // GPD: shift = g * 0.3 * voxel along (1,1,1)
constexpr int kTableBits = 10;   // hash bits per realization
constexpr int kQuantiles = 64;   // table entries: the top 6 of those bits pick one
constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ull;
constexpr int kPerHash = 64 / kTableBits;  // images per 64-bit voxel hash

inline int jitter_shift(int realization) { return 64 - kTableBits * (realization % kPerHash + 1); }

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Quantiles of N(0,1) at (i + 0.5) / 64, by bisection (once), rounded to
// float: the jitter arithmetic is float. 64 entries: four AVX-512 registers,
// so the lookup is two permutes and a blend instead of a gather.
const std::array<float, kQuantiles>& normal_table() {
  static const std::array<float, kQuantiles> table = [] {
    std::array<float, kQuantiles> t{};
    for (size_t i = 0; i < t.size(); ++i) {
      const double p = (i + 0.5) / t.size();
      double lo = -10, hi = 10;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (normal_cdf(mid) < p ? lo : hi) = mid;
      }
      t[i] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

// Bits of the voxel hash to drop for realization r's table index.
inline int table_shift(int realization) { return jitter_shift(realization) + kTableBits - 6; }

inline uint64_t mix(uint64_t z) {  // splitmix64 finalizer
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline uint64_t voxel_key(int ix, int iy, int iz) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(ix)) << 42) ^
         (static_cast<uint64_t>(static_cast<uint32_t>(iy)) << 21) ^
         static_cast<uint64_t>(static_cast<uint32_t>(iz));
}

}  // namespace
}  // namespace grasp_detail

double occlusion_jitter(int ix, int iy, int iz, int realization) {
  using namespace grasp_detail;
  // One 64-bit hash serves six images: image r takes bits 63 - 10 (r % 6) down.
  const uint64_t hash = mix(voxel_key(ix, iy, iz) + kGolden * (realization / kPerHash + 1));
  return normal_table()[(hash >> table_shift(realization)) & (kQuantiles - 1)];
}

namespace grasp_detail {

void occlusion_mark_region(const Setup& st, double h, const double reach[3], double elo[3],
                           double ehi[3]) {
  // A position q (world) marks the voxel of low corner c = h trunc(q / h),
  // so per world axis b, e_b = q_b - c_b lies in [0, h) when q_b >= 0 and in
  // (-h, 0] when q_b < 0 (truncation toward zero). In the hand frame
  // (p_h = R (p - s)), q_a - c_a = sum_b R_ab e_b, so q_a lies in
  // [c_a + dlo_a, c_a + dhi_a] with dlo_a = sum_b min(R_ab e_b),
  // dhi_a = sum_b max(R_ab e_b) over the e_b range of axis b:
  //   q_b >= 0:  R_ab e_b in [min(0, R_ab h), max(0, R_ab h)],
  //   q_b < 0:   R_ab e_b in [min(0, -R_ab h), max(0, -R_ab h)],
  //   either:    R_ab e_b in [-|R_ab| h, |R_ab| h].
  // A corner that matters lies in [lo_a - reach_a, hi_a + reach_a], so its
  // marks lie in [lo_a - reach_a + dlo_a, hi_a + reach_a + dhi_a]; the width
  // grows by h sum_b |R_ab| in all (half of the symmetric +-h sum_b |R_ab|)
  // unless a world axis's range straddles 0.
  //
  // The sign of q_b: those positions lie in the box grown symmetrically
  // (margin sym_a = reach_a + 1e-5 + h sum_b |R_ab| per side), 1e-5 inside it
  // per hand axis, hence at least 1e-5 (sum_a |R_ab| >= 1 for a rotation)
  // inside its world box per world axis, far more than the rounding of that
  // box: if its low end is >= 0 every q_b > 0, if its high end is < 0 every
  // q_b < 0, otherwise both sides count.
  //
  // + 10 um on every side: far above the rounding of the float ray clip and
  // of the products here.
  double sym_lo[3], sym_hi[3];
  const double lo[3] = {st.x0, st.y0, st.z0}, hi[3] = {st.x1, st.y1, st.z1};
  for (int a = 0; a < 3; ++a) {
    const double sym = reach[a] + 1e-5 +
                       h * (std::fabs(st.R[a][0]) + std::fabs(st.R[a][1]) + std::fabs(st.R[a][2]));
    sym_lo[a] = lo[a] - sym;
    sym_hi[a] = hi[a] + sym;
  }
  Eigen::Vector3d wlo, whi;
  st.world_box(sym_lo, sym_hi, wlo, whi);
  for (int a = 0; a < 3; ++a) {
    double dlo = 0, dhi = 0;
    for (int b = 0; b < 3; ++b) {
      const double r = st.R[a][b] * h;
      if (wlo[b] >= 0) {
        dlo += std::min(0.0, r);
        dhi += std::max(0.0, r);
      } else if (whi[b] < 0) {
        dlo += std::min(0.0, -r);
        dhi += std::max(0.0, -r);
      } else {
        dlo -= std::fabs(r);
        dhi += std::fabs(r);
      }
    }
    elo[a] = lo[a] - reach[a] - 1e-5 + dlo;
    ehi[a] = hi[a] + reach[a] + 1e-5 + dhi;
  }
}

size_t add_occlusion(const Job& job, const Setup& st, Workspace& ws, const double centroid[3]) {
  const EncoderCloud& cloud = *job.cloud;
  const double h = job.voxel, inv_h = 1.0 / h;
  const std::array<float, kQuantiles>& table = normal_table();
  static const double gmax = [&table] {
    double g = 0;
    for (float v : table) g = std::max(g, std::fabs(static_cast<double>(v)));
    return g;
  }();
  // The jitter direction (1,1,1) * 0.3 * voxel in the hand frame and, per
  // hand axis, the largest corner shift (reach); corners farther than that
  // from the cuboid cannot matter, and occlusion_mark_region gives the box
  // the marked positions of those that can lie in.
  // (The jitter itself is float: reach covers its rounding, about 1e-9 m.)
  float jh[3];
  double reach[3];
  for (int a = 0; a < 3; ++a) {
    jh[a] = static_cast<float>(kJitter * h * (st.R[a][0] + st.R[a][1] + st.R[a][2]));
    reach[a] = gmax * std::fabs(static_cast<double>(jh[a])) + 1e-7;
  }
  double elo[3], ehi[3];
  occlusion_mark_region(st, h, reach, elo, ehi);
  Eigen::Vector3d wlo, whi;
  st.world_box(elo, ehi, wlo, whi);
  // The voxel box: every step mark_rays makes lies within 5 um of
  // [elo, ehi] per hand axis (RayJob), hence within 5 sqrt 3 < 10 um of
  // [wlo, whi] (that box's world AABB) per world axis; a mark's voxel
  // trunc(q * inv_h), computed as in mark_rays, is monotonic in q, so the
  // voxels trunc((wlo - 10 um) inv_h) .. trunc((whi + 10 um) inv_h) hold
  // every mark.
  int lat_lo[3], dims[3];
  for (int k = 0; k < 3; ++k) {
    lat_lo[k] = static_cast<int>((wlo[k] - 1e-5) * inv_h);
    dims[k] = static_cast<int>((whi[k] + 1e-5) * inv_h) - lat_lo[k] + 1;
  }
  const size_t nvox = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
  // One byte per voxel of the box, all zero between candidates (list_voxels
  // resets it below).
  if (ws.vox.size() < nvox + 8) ws.vox.resize(nvox + 8, 0);
  const int ncam = static_cast<int>(cloud.cameras().size());

  // Cameras that see at least one neighbourhood point take part; the
  // occluded set is what all of them miss (GPD intersects the cameras' sets):
  // camera slot a raises a voxel from a to a + 1, so the occluded voxels end
  // at `active`.
  if (!ws.seen_ok) {  // else the same neighbourhood as the last candidate's
    ws.seen = 0;
    for (uint32_t i : ws.neighbours) ws.seen |= cloud.mask()[i];
    ws.seen_ok = true;
  }
  const uint32_t seen = ws.seen;
  int active = 0;
  for (int c = 0; c < ncam; ++c) active += (seen >> c) & 1u;
  if (active == 0) return 0;

  const int K = job.steps;
  if (static_cast<int>(ws.steps.size()) != K + 16) {
    ws.steps.resize(K + 16);  // + 16 padding entries for whole vectors
    for (int k = 0; k < K + 16; ++k) ws.steps[k] = (std::min(k, K - 1) + 0.5) / K;
  }
  const OcclusionKernels& kern = occlusion_kernels();
  RayJob rj{};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) rj.R[a][b] = static_cast<float>(st.R[a][b]);
    rj.s[a] = st.sf[a];
    rj.elo[a] = static_cast<float>(elo[a]);
    rj.ehi[a] = static_cast<float>(ehi[a]);
    rj.lat_lo[a] = lat_lo[a];
    rj.dims[a] = dims[a];
  }
  rj.inv_h = inv_h;
  rj.steps = K;
  ws.ray_u.resize(3 * static_cast<size_t>(K + 16));
  for (int a = 0; a < 3; ++a) rj.ur[a] = ws.ray_u.data() + a * (K + 16);
  int slot = 0;
  for (int c = 0; c < ncam; ++c) {
    if (!((seen >> c) & 1u)) continue;
    const int this_slot = slot++;
    const Eigen::Vector3d& cam = cloud.cameras()[c];
    const double d[3] = {centroid[0] - cam[0], centroid[1] - cam[1], centroid[2] - cam[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0)) continue;  // camera at the centroid: no direction, nothing occluded
    for (int k = 0; k < 3; ++k) rj.ray[k] = job.radius * d[k] / len;
    for (int k = 0; k < 3; ++k)
      rj.ray_h[k] = static_cast<float>(st.R[k][0] * rj.ray[0] + st.R[k][1] * rj.ray[1] +
                                       st.R[k][2] * rj.ray[2]);
    // One active camera whose rays the last candidate of this hand set
    // gathered: they are still in ws (the same neighbourhood and centroid).
    const bool cached = active == 1 && ws.rays_camera == c;
    size_t rays = cached ? ws.rays : 0;
    if (!cached) {
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < K + 16; ++k) ws.ray_u[a * (K + 16) + k] = ws.steps[k] * rj.ray[a];
      const uint32_t bit = 1u << c;
      const size_t nb = ws.neighbours.size();
      if (ws.ray_x.size() < nb) {
        for (auto* v : {&ws.ray_x, &ws.ray_y, &ws.ray_z}) v->resize(nb);
      }
      // The points this camera sees (branch-free compaction).
      const float *X = cloud.x(), *Y = cloud.y(), *Z = cloud.z();
      const uint32_t* mask = cloud.mask();
      float *rx = ws.ray_x.data(), *ry = ws.ray_y.data(), *rz = ws.ray_z.data();
      for (uint32_t i : ws.neighbours) {
        rx[rays] = X[i];
        ry[rays] = Y[i];
        rz[rays] = Z[i];
        rays += (mask[i] & bit) != 0;
      }
      ws.rays_camera = active == 1 ? c : -1;
      ws.rays = rays;
    }
    rj.x = ws.ray_x.data();
    rj.y = ws.ray_y.data();
    rj.z = ws.ray_z.data();
    rj.n = static_cast<int>(rays);
    rj.slot = static_cast<uint8_t>(this_slot);
    const size_t need = (2 + static_cast<size_t>(K)) * rays + 16;
    if (ws.ray_scratch.size() < need) ws.ray_scratch.resize(need);
    kern.mark_rays(rj, ws.vox.data(), ws.ray_scratch.data());
  }
  // The occluded voxels (every active camera marked them); the box is reset.
  if (ws.vlist.size() < nvox + 64) ws.vlist.resize(nvox + 64);
  const int listed = kern.list_voxels(ws.vox.data(), static_cast<int>(nvox),
                                      static_cast<uint8_t>(active), ws.vlist.data());

  // The occluded voxels that can reach the cuboid.
  int m = listed;
  if (m == 0) return 0;
  if (static_cast<int>(ws.hx.size()) < m) {
    ws.keep.resize(4 * static_cast<size_t>(m));
    ws.corner.resize(3 * static_cast<size_t>(m));
    for (auto* v : {&ws.hx, &ws.hy, &ws.hz}) v->resize(m);
    for (auto* v : {&ws.vkey, &ws.vhash}) v->resize(m);
  }
  if (ws.e0.empty()) {
    for (auto* v : {&ws.e0, &ws.e1, &ws.e2}) v->resize(kJitterBlock);
    ws.vg.resize(kJitterBlock);
  }
  VoxelJob vj{};
  vj.idx = ws.vlist.data();
  vj.n = m;
  for (int a = 0; a < 3; ++a) {
    vj.dims[a] = dims[a];
    vj.lat_lo[a] = lat_lo[a];
    for (int b = 0; b < 3; ++b) vj.R[a][b] = st.R[a][b];
    vj.s[a] = st.s[a];
  }
  vj.h = h;
  vj.rlo[0] = st.x0 - reach[0];
  vj.rlo[1] = st.y0 - reach[1];
  vj.rlo[2] = st.z0 - reach[2];
  vj.rhi[0] = st.x1 + reach[0];
  vj.rhi[1] = st.y1 + reach[1];
  vj.rhi[2] = st.z1 + reach[2];
  m = kern.corners(vj, {ws.hx.data(), ws.hy.data(), ws.hz.data(), ws.vkey.data(), ws.keep.data(),
                        ws.corner.data()});
  if (m == 0) return 0;

  // Packed accumulators: no cell holds more than m points, so with
  // cbits >= bit width of m the count sits in the top cbits bits and the
  // fixed-point value sum (each value < 1 + float rounding, scale 2^F,
  // F = min(24, 63 - 2 cbits): a float value has 24 bits) below.
  int cbits = 16;
  while ((int64_t{1} << cbits) <= m) ++cbits;
  const int count_shift = 64 - cbits;
  const int fbits = std::min(24, 64 - 2 * cbits - 1);
  const double scale = std::ldexp(1.0, fbits);

  JitterJob jj{};
  jj.hx = ws.hx.data();
  jj.hy = ws.hy.data();
  jj.hz = ws.hz.data();
  jj.hash = ws.vhash.data();
  jj.n = m;
  for (int a = 0; a < 3; ++a) jj.jh[a] = jh[a];
  jj.table = table.data();
  jj.x0 = static_cast<float>(st.x0);
  jj.x1 = static_cast<float>(st.x1);
  jj.y0 = static_cast<float>(st.y0);
  jj.y1 = static_cast<float>(st.y1);
  jj.z0 = static_cast<float>(st.z0);
  jj.z1 = static_cast<float>(st.z1);
  jj.k0 = static_cast<float>(st.k0);
  jj.k1 = static_cast<float>(st.k1);
  jj.k2 = static_cast<float>(st.k2);
  jj.iu0 = static_cast<float>(st.iu0);
  jj.iu1 = static_cast<float>(st.iu1);
  jj.iu2 = static_cast<float>(st.iu2);
  jj.scale = static_cast<float>(scale);
  jj.unit = uint64_t{1} << count_shift;
  jj.size = st.size;
  int32_t range[7];
  const int S = st.size;
  size_t added = 0;
  for (int r = 0; r < job.realizations; ++r) {
    if (r % kPerHash == 0)
      kern.hashes(ws.vkey.data(), m, kGolden * (r / kPerHash + 1), ws.vhash.data());
    jj.shift = table_shift(r);
    const JitterOut jo{
        {ws.proj[0].sacc[r].data(), ws.proj[1].sacc[r].data(), ws.proj[2].sacc[r].data()},
        ws.e0.data(),
        ws.e1.data(),
        ws.e2.data(),
        ws.vg.data(),
        range};
    kern.jitter(jj, jo);
    if (r == 0) added = static_cast<size_t>(range[6]);
    if (range[6] == 0) continue;  // nothing inside: the boxes stay empty
    // Rows from the first cell coordinate (flipped), columns from the second.
    const int lo0 = range[0], hi0 = range[1], lo1 = range[2], hi1 = range[3], lo2 = range[4],
              hi2 = range[5];
    ws.proj[0].sbox[r] = {S - 1 - hi0, S - 1 - lo0, lo1, hi1};
    ws.proj[1].sbox[r] = {S - 1 - hi2, S - 1 - lo2, lo1, hi1};
    ws.proj[2].sbox[r] = {S - 1 - hi2, S - 1 - lo2, lo0, hi0};
  }
  ws.count_shift = count_shift;
  ws.inv_scale = 1.0 / scale;
  return added;
}

}  // namespace grasp_detail
}  // namespace dome
