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
// index and the image number. The median of a few realizations is closer to
// any one GPD run than two GPD runs are to each other (docs/encoders.md has
// the figures); the hash makes it independent of threads and call order.
#include <array>
#include <cstring>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"

namespace dome {
namespace grasp_detail {

namespace {

constexpr double kSqrt3 = 1.7320508075688772;
constexpr double kJitter = 0.3;  // GPD: shift = g * 0.3 * voxel along (1,1,1)
constexpr int kTableBits = 10;
constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ull;

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Quantiles of N(0,1) at (i + 0.5) / 1024, by bisection (once).
const std::array<double, 1 << kTableBits>& normal_table() {
  static const std::array<double, 1 << kTableBits> table = [] {
    std::array<double, 1 << kTableBits> t{};
    for (size_t i = 0; i < t.size(); ++i) {
      const double p = (i + 0.5) / t.size();
      double lo = -10, hi = 10;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (normal_cdf(mid) < p ? lo : hi) = mid;
      }
      t[i] = 0.5 * (lo + hi);
    }
    return t;
  }();
  return table;
}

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

// Raw pointers to one realization's accumulators of the three projections.
struct Acc {
  uint32_t* count[3];
  double* sum[3];
  std::vector<int>* touched[3];
};

// Occlusion points are Dome's own (jittered) points, never on a border by
// construction of GPD's candidates, so plain truncation gives the cells.
inline void accumulate(const Setup& st, const Acc& acc, double hx, double hy, double hz) {
  const int S = st.size;
  const double e0 = hx - st.x0, e1 = hy - st.y0, e2 = hz - st.z0;
  const int c0 = std::min(static_cast<int>(e0 * st.k0), S - 1);
  const int c1 = std::min(static_cast<int>(e1 * st.k1), S - 1);
  const int c2 = std::min(static_cast<int>(e2 * st.k2), S - 1);
  const int cell[3] = {(S - 1 - c0) * S + c1, (S - 1 - c2) * S + c1, (S - 1 - c2) * S + c0};
  const double value[3] = {e2 * st.iu2, e0 * st.iu0, e1 * st.iu1};
  for (int p = 0; p < 3; ++p) {
    const int c = cell[p];
    if (acc.count[p][c]++ == 0) acc.touched[p]->push_back(c);
    acc.sum[p][c] += value[p];
  }
}

}  // namespace
}  // namespace grasp_detail

double occlusion_jitter(int ix, int iy, int iz, int realization) {
  using namespace grasp_detail;
  return normal_table()[mix(voxel_key(ix, iy, iz) + kGolden * (realization + 1)) >>
                        (64 - kTableBits)];
}

namespace grasp_detail {

image_ops::Box touched_box(const std::vector<int>& cells, const Workspace& ws, int S) {
  image_ops::Box b{S, -1, S, -1};
  for (int cell : cells) {
    const int r = ws.row_of[cell], c = ws.col_of[cell];
    b.r0 = std::min(b.r0, r);
    b.r1 = std::max(b.r1, r);
    b.c0 = std::min(b.c0, c);
    b.c1 = std::max(b.c1, c);
  }
  return b;
}

size_t add_occlusion(const Job& job, const Setup& st, Workspace& ws, const double centroid[3]) {
  const EncoderCloud& cloud = *job.cloud;
  const double h = job.voxel, inv_h = 1.0 / h;
  // A marked position lies within h*sqrt(3) of its voxel's corner, and the
  // corner moves by at most |g| * 0.3 * h * sqrt(3) (|g| <= 3.3 in the table):
  // marks farther than that from the cuboid cannot matter.
  const double margin = h * kSqrt3 * (1.0 + kJitter * 3.4) + 1e-9;
  const double elo[3] = {st.x0 - margin, st.y0 - margin, st.z0 - margin};
  const double ehi[3] = {st.x1 + margin, st.y1 + margin, st.z1 + margin};
  Eigen::Vector3d wlo, whi;
  st.world_box(elo, ehi, wlo, whi);
  int lat_lo[3], dims[3];
  for (int k = 0; k < 3; ++k) {
    lat_lo[k] = static_cast<int>(std::floor(wlo[k] * inv_h)) - 1;
    dims[k] = static_cast<int>(std::floor(whi[k] * inv_h)) + 1 - lat_lo[k] + 1;
  }
  const int wpr = (dims[0] + 63) / 64;
  const size_t words = static_cast<size_t>(wpr) * dims[1] * dims[2];
  const int ncam = static_cast<int>(cloud.cameras().size());

  // Cameras that see at least one neighbourhood point take part; the
  // occluded set is what all of them miss (GPD intersects the cameras' sets).
  uint32_t seen = 0;
  for (uint32_t i : ws.neighbours) seen |= cloud.mask()[i];
  int active = 0;
  for (int c = 0; c < ncam; ++c) active += (seen >> c) & 1u;
  if (active == 0) return 0;
  ws.bits.assign(words * active, 0);

  const int K = job.steps;
  if (static_cast<int>(ws.steps.size()) != K) {
    ws.steps.resize(K);
    for (int k = 0; k < K; ++k) ws.steps[k] = (k + 0.5) / K;
  }
  int slot = 0;
  for (int c = 0; c < ncam; ++c) {
    if (!((seen >> c) & 1u)) continue;
    uint64_t* bits = ws.bits.data() + words * slot++;
    const Eigen::Vector3d& cam = cloud.cameras()[c];
    const double d[3] = {centroid[0] - cam[0], centroid[1] - cam[1], centroid[2] - cam[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0)) continue;  // camera at the centroid: no direction, nothing occluded
    double sv[3], sh[3], inv_sh[3];
    for (int k = 0; k < 3; ++k) sv[k] = job.radius * d[k] / len;
    for (int k = 0; k < 3; ++k) {
      sh[k] = st.R[k][0] * sv[0] + st.R[k][1] * sv[1] + st.R[k][2] * sv[2];
      inv_sh[k] = std::fabs(sh[k]) > 1e-15 ? 1.0 / sh[k] : 0.0;
    }
    const uint32_t bit = 1u << c;
    for (uint32_t i : ws.neighbours) {
      if (!(cloud.mask()[i] & bit)) continue;
      const double px = cloud.x()[i], py = cloud.y()[i], pz = cloud.z()[i];
      double ph[3];
      st.to_hand(px, py, pz, ph[0], ph[1], ph[2]);
      // Clip the ray p + t * s, t in [0, 1], to the expanded cuboid.
      double t0 = 0, t1 = 1;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (inv_sh[k] == 0.0) {
          miss = ph[k] <= elo[k] || ph[k] >= ehi[k];
        } else {
          double ta = (elo[k] - ph[k]) * inv_sh[k], tb = (ehi[k] - ph[k]) * inv_sh[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          miss = t0 > t1;
        }
      }
      if (miss) continue;
      // Steps whose U lies in [t0, t1], widened by one on each side.
      const int kb = std::max(0, static_cast<int>(std::floor(t0 * K - 0.5)) - 1);
      const int ke = std::min(K - 1, static_cast<int>(std::ceil(t1 * K - 0.5)) + 1);
      for (int k = kb; k <= ke; ++k) {
        const double u = ws.steps[k];
        const int ix = static_cast<int>((px + u * sv[0]) * inv_h) - lat_lo[0];
        const int iy = static_cast<int>((py + u * sv[1]) * inv_h) - lat_lo[1];
        const int iz = static_cast<int>((pz + u * sv[2]) * inv_h) - lat_lo[2];
        if (static_cast<unsigned>(ix) >= static_cast<unsigned>(dims[0]) ||
            static_cast<unsigned>(iy) >= static_cast<unsigned>(dims[1]) ||
            static_cast<unsigned>(iz) >= static_cast<unsigned>(dims[2]))
          continue;
        bits[(static_cast<size_t>(iz) * dims[1] + iy) * wpr + (ix >> 6)] |= uint64_t(1)
                                                                            << (ix & 63);
      }
    }
  }
  for (int a = 1; a < active; ++a)
    for (size_t i = 0; i < words; ++i) ws.bits[i] &= ws.bits[words * a + i];

  // The jitter direction (1,1,1) * 0.3 * voxel in the hand frame.
  double jh[3];
  for (int k = 0; k < 3; ++k) jh[k] = kJitter * h * (st.R[k][0] + st.R[k][1] + st.R[k][2]);
  const double reach = 3.4 * kJitter * h * kSqrt3;  // largest corner shift
  const int R = job.realizations;
  Acc acc[kMaxRealizations];
  for (int r = 0; r < R; ++r)
    for (int p = 0; p < 3; ++p) {
      acc[r].count[p] = ws.proj[p].scount[r].data();
      acc[r].sum[p] = ws.proj[p].ssum[r].data();
      acc[r].touched[p] = &ws.proj[p].stouched[r];
    }
  const double* table = normal_table().data();
  size_t added = 0;
  for (int iz = 0; iz < dims[2]; ++iz)
    for (int iy = 0; iy < dims[1]; ++iy)
      for (int wx = 0; wx < wpr; ++wx) {
        uint64_t word = ws.bits[(static_cast<size_t>(iz) * dims[1] + iy) * wpr + wx];
        while (word) {
          const int ix = wx * 64 + __builtin_ctzll(word);
          word &= word - 1;
          const int gx = lat_lo[0] + ix, gy = lat_lo[1] + iy, gz = lat_lo[2] + iz;
          double hx, hy, hz;
          st.to_hand(gx * h, gy * h, gz * h, hx, hy, hz);
          if (hx <= st.x0 - reach || hx >= st.x1 + reach || hy <= st.y0 - reach ||
              hy >= st.y1 + reach || hz <= st.z0 - reach || hz >= st.z1 + reach)
            continue;
          const uint64_t key = voxel_key(gx, gy, gz);
          for (int r = 0; r < R; ++r) {
            // = occlusion_jitter(gx, gy, gz, r)
            const double g = table[mix(key + kGolden * (r + 1)) >> (64 - kTableBits)];
            const double qx = hx + g * jh[0], qy = hy + g * jh[1], qz = hz + g * jh[2];
            if (!st.in_cuboid(qx, qy, qz)) continue;
            accumulate(st, acc[r], qx, qy, qz);
            added += r == 0;
          }
        }
      }
  return added;
}

void finish_occlusion(const Job& job, const Setup& st, Workspace& ws, int p, float* plane,
                      float* out, bool zero) {
  const int S = st.size, pixels = S * S;
  const int R = job.realizations;
  Projection& pr = ws.proj[p];
  const int* pad_of = ws.pad_of.data();
  for (int r = 0; r < R; ++r) {
    float* img = R == 1 ? out : ws.images.data() + static_cast<size_t>(r) * pixels;
    if (!zero) {
      float top = 0;
      for (int cell : pr.stouched[r]) {
        const float mean = static_cast<float>(pr.ssum[r][cell] / pr.scount[r][cell]);
        plane[pad_of[cell]] = mean;
        top = std::max(top, mean);
      }
      for (int cell : pr.stouched[r]) plane[pad_of[cell]] = top - plane[pad_of[cell]];
      const float* in = plane;
      image_ops::dilate_scale(&in, 1, S, touched_box(pr.stouched[r], ws, S), &img);
    }
    for (int cell : pr.stouched[r]) {
      plane[pad_of[cell]] = 0.f;
      pr.ssum[r][cell] = 0.0;
      pr.scount[r][cell] = 0;
    }
    pr.stouched[r].clear();
  }
  if (zero || R == 1) return;
  const float* im = ws.images.data();
  if (R == 3) {
    const float *a = im, *b = im + pixels, *c = im + 2 * pixels;
    for (int i = 0; i < pixels; ++i)
      out[i] = std::max(std::min(a[i], b[i]), std::min(std::max(a[i], b[i]), c[i]));
    return;
  }
  float v[kMaxRealizations];
  for (int i = 0; i < pixels; ++i) {
    for (int r = 0; r < R; ++r) v[r] = im[static_cast<size_t>(r) * pixels + i];
    std::nth_element(v, v + R / 2, v + R);
    out[i] = v[R / 2];
  }
}

}  // namespace grasp_detail
}  // namespace dome
