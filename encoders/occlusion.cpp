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
#include <climits>
#include <cstring>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"
#include "dome/encoders/occlusion_detail.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome {
namespace grasp_detail {

namespace {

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

namespace {

float jitter_gmax() {
  static const float g = [] {
    float m = 0;
    for (float v : normal_table()) m = std::max(m, std::fabs(v));
    return m;
  }();
  return g;
}

}  // namespace

CandidateRegion candidate_region(const Setup& st, double h) {
  CandidateRegion c{};
  const double gmax = jitter_gmax();
  for (int a = 0; a < 3; ++a) {
    c.jh[a] = static_cast<float>(kJitter * h * (st.R[a][0] + st.R[a][1] + st.R[a][2]));
    c.reach[a] = gmax * std::fabs(static_cast<double>(c.jh[a])) + 1e-7;
  }
  occlusion_mark_region(st, h, c.reach, c.elo, c.ehi);
  Eigen::Vector3d wlo, whi;
  st.world_box(c.elo, c.ehi, wlo, whi);
  const double inv_h = 1.0 / h;
  for (int k = 0; k < 3; ++k) {
    c.lat_lo[k] = static_cast<int>((wlo[k] - 1e-5) * inv_h);
    c.lat_hi[k] = static_cast<int>((whi[k] + 1e-5) * inv_h);
  }
  return c;
}

LatticeJob lattice_job(const Workspace& ws, const int32_t* idx, int n, double h) {
  LatticeJob lj{};
  lj.idx = idx;
  lj.n = n;
  for (int k = 0; k < 3; ++k) {
    lj.dims[k] = ws.occ_dims[k];
    lj.lat_lo[k] = ws.occ_lat_lo[k];
    lj.s[k] = ws.occ_s[k];
  }
  lj.h = h;
  return lj;
}

void occlusion_quantiles(const Job& job, const uint64_t* keys, int n, uint64_t* hash,
                         float* const* g) {
  for (int r = 0; r < job.realizations; ++r) {
    if (r % kPerHash == 0) occlusion_kernels().hashes(keys, n, kGolden * (r / kPerHash + 1), hash);
    occlusion_kernels().quantiles(hash, n, table_shift(r), normal_table().data(), g[r]);
  }
}

size_t add_occlusion(const Job& job, const Setup& st, Workspace& ws, const double centroid[3],
                     const HandSetFrames& set) {
  if (!ws.occ_ok) {
    // The first candidate of the hand set that needs them marks them for
    // all, unless the set's candidates lie so far apart that the box around
    // all of them is more than twice their own boxes together (frames a
    // caller put anywhere); then each candidate marks its own.
    std::vector<Setup>& setups = ws.occ_setups;
    setups.clear();
    if (!ws.occ_per_candidate && set.count > 1) {
      double own = 0;
      int lo[3] = {INT_MAX, INT_MAX, INT_MAX}, hi[3] = {INT_MIN, INT_MIN, INT_MIN};
      for (int n = 0; n < set.count; ++n) {
        setups.push_back(make_setup(job, set.frames[n]));
        const CandidateRegion c = candidate_region(setups.back(), job.voxel);
        double v = 1;
        for (int k = 0; k < 3; ++k) {
          v *= c.lat_hi[k] - c.lat_lo[k] + 1;
          lo[k] = std::min(lo[k], c.lat_lo[k]);
          hi[k] = std::max(hi[k], c.lat_hi[k]);
        }
        own += v;
      }
      const double all = double(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
      ws.occ_per_candidate = all > 2 * own;
    }
    if (ws.occ_per_candidate || set.count <= 1) {
      setups.assign(1, st);
      mark_hand_set(job, setups, ws, centroid);  // occ_ok stays false
    } else {
      mark_hand_set(job, setups, ws, centroid);
      ws.occ_ok = true;
    }
  }
  const CandidateRegion region = candidate_region(st, job.voxel);
  const float* jh = region.jh;
  const double* reach = region.reach;
  const OcclusionKernels& kern = occlusion_kernels();

  // The occluded voxels that can reach the cuboid, with their quantiles.
  const int listed = ws.occ_listed;
  if (listed == 0) return 0;
  const int R = job.realizations;
  if (ws.hx.size() < static_cast<size_t>(listed))
    for (auto* v : {&ws.hx, &ws.hy, &ws.hz}) v->resize(listed);
  if (ws.cg.size() < R * ws.hx.size()) ws.cg.resize(R * ws.hx.size());
  if (ws.e0.empty()) {
    for (auto* v : {&ws.e0, &ws.e1, &ws.e2}) v->resize(kJitterBlock);
    ws.keep.resize(kCornerRun);
  }
  float* cg[kMaxQuantileSets];
  const float* sg[kMaxQuantileSets];
  for (int r = 0; r < R; ++r) {
    cg[r] = ws.cg.data() + static_cast<size_t>(r) * ws.hx.size();
    sg[r] = ws.occ_shared ? ws.occ_g.data() + static_cast<size_t>(r) * listed : nullptr;
  }
  VoxelJob vj{};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) vj.R[a][b] = st.R[a][b];
  vj.rlo[0] = st.x0 - reach[0];
  vj.rlo[1] = st.y0 - reach[1];
  vj.rlo[2] = st.z0 - reach[2];
  vj.rhi[0] = st.x1 + reach[0];
  vj.rhi[1] = st.y1 + reach[1];
  vj.rhi[2] = st.z1 + reach[2];
  int m = 0;
  if (ws.occ_shared) {
    // The hand set's corners and quantiles.
    vj.dx = ws.occ_d.data();
    vj.dy = ws.occ_d.data() + listed;
    vj.dz = ws.occ_d.data() + 2 * static_cast<size_t>(listed);
    vj.g = sg;
    vj.ng = R;
    vj.n = listed;
    m = kern.corners(vj, {ws.hx.data(), ws.hy.data(), ws.hz.data(), cg, nullptr, ws.keep.data()});
  } else {
    // This candidate alone: runs of voxels decoded and kept (in the L1
    // cache), then the quantiles of those kept.
    if (ws.vkey.size() < static_cast<size_t>(listed)) ws.vkey.resize(listed);
    if (ws.run_d.empty()) {
      ws.run_d.resize(3 * kCornerRun);
      ws.run_key.resize(kCornerRun);
    }
    float* none[1] = {nullptr};
    vj.dx = ws.run_d.data();
    vj.dy = ws.run_d.data() + kCornerRun;
    vj.dz = ws.run_d.data() + 2 * kCornerRun;
    vj.key = ws.run_key.data();
    for (int begin = 0; begin < listed; begin += kCornerRun) {
      vj.n = std::min(kCornerRun, listed - begin);
      kern.lattice(lattice_job(ws, ws.vlist.data() + begin, vj.n, job.voxel),
                   {ws.run_d.data(), ws.run_d.data() + kCornerRun, ws.run_d.data() + 2 * kCornerRun,
                    ws.run_key.data()});
      m += kern.corners(vj, {ws.hx.data() + m, ws.hy.data() + m, ws.hz.data() + m, none,
                             ws.vkey.data() + m, ws.keep.data()});
    }
    if (ws.vhash.size() < static_cast<size_t>(m)) ws.vhash.resize(m);
    occlusion_quantiles(job, ws.vkey.data(), m, ws.vhash.data(), cg);
  }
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
  jj.n = m;
  for (int a = 0; a < 3; ++a) jj.jh[a] = jh[a];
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
    jj.g = cg[r];
    const JitterOut jo{
        {ws.proj[0].sacc[r].data(), ws.proj[1].sacc[r].data(), ws.proj[2].sacc[r].data()},
        ws.e0.data(),
        ws.e1.data(),
        ws.e2.data(),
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
