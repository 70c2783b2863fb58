// The occlusion kernels (encoders/occlusion_kernels.inc) compiled for AVX2
// and AVX-512 give the same bits as the baseline build, on random data of odd
// sizes (the paths the CPU lacks are skipped).
#include "dome/encoders/occlusion_kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "test_util.hpp"

namespace dome::test {
namespace {

using grasp_detail::JitterJob;
using grasp_detail::JitterOut;
using grasp_detail::OcclusionKernels;
using grasp_detail::RayClip;
using grasp_detail::RayJob;

std::vector<Isa> simd_isas() {
  std::vector<Isa> v;
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) v.push_back(isa);
  return v;
}

// A random orthonormal matrix (Gram-Schmidt of random columns).
void random_rotation(std::mt19937& rng, double R[3][3]) {
  std::normal_distribution<double> n(0, 1);
  double a[3] = {n(rng), n(rng), n(rng)}, b[3] = {n(rng), n(rng), n(rng)};
  auto norm = [](double* v) {
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) v[k] /= l;
  };
  norm(a);
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  for (int k = 0; k < 3; ++k) b[k] -= d * a[k];
  norm(b);
  const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                       a[0] * b[1] - a[1] * b[0]};
  for (int k = 0; k < 3; ++k) {
    R[0][k] = a[k];
    R[1][k] = b[k];
    R[2][k] = c[k];
  }
}

TEST(OcclusionKernels, MarkRaysSameOnEveryIsa) {
  std::mt19937 rng(test_seed());
  std::uniform_real_distribution<float> pos(-0.1f, 0.1f);
  const OcclusionKernels& ref = grasp_detail::occlusion_kernels(Isa::Scalar);
  for (int n : {0, 1, 7, 33, 250, 1001}) {
    std::vector<float> x(n), y(n), z(n);
    const double s[3] = {0.31, -0.17, 0.52};
    for (int i = 0; i < n; ++i) {
      x[i] = static_cast<float>(s[0] + pos(rng));
      y[i] = static_cast<float>(s[1] + pos(rng));
      z[i] = static_cast<float>(s[2] + pos(rng));
    }
    // One to three clip boxes (a hand set), each with its own rotation.
    const int nclips = 1 + n % 3;
    std::vector<std::array<std::array<double, 3>, 3>> R(nclips);
    std::vector<RayClip> clips(nclips);
    const double ray[3] = {0.03, -0.06, 0.075};
    for (int c = 0; c < nclips; ++c) {
      double r[3][3];
      random_rotation(rng, r);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          R[c][a][b] = r[a][b];
          clips[c].R[a][b] = static_cast<float>(r[a][b]);
        }
        clips[c].ray_h[a] =
            static_cast<float>(r[a][0] * ray[0] + r[a][1] * ray[1] + r[a][2] * ray[2]);
        clips[c].elo[a] = -0.04f + 0.01f * c;
        clips[c].ehi[a] = 0.05f - 0.01f * c;
      }
      // A ray parallel to a face.
      clips[c].ray_h[1] = n % 2 ? 0.f : clips[c].ray_h[1];
    }
    const int K = 33;
    std::vector<double> u(K + 16);  // + 16 padding entries (RayJob::u)
    for (int k = 0; k < K + 16; ++k) u[k] = (std::min(k, K - 1) + 0.5) / K;
    RayJob j{};
    j.x = x.data();
    j.y = y.data();
    j.z = z.data();
    j.n = n;
    j.clips = clips.data();
    j.nclips = nclips;
    for (int a = 0; a < 3; ++a) {
      j.s[a] = static_cast<float>(s[a]);
      j.ray[a] = ray[a];
    }
    j.inv_h = 1 / 0.003;
    std::vector<double> ur(3 * (K + 16));
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < K + 16; ++k) ur[a * (K + 16) + k] = u[k] * ray[a];
      j.ur[a] = ur.data() + a * (K + 16);
    }
    j.steps = K;
    for (int a = 0; a < 3; ++a) {
      j.lat_lo[a] = static_cast<int>(std::floor((s[a] - 0.12) / 0.003));
      j.dims[a] = 83 + a;  // odd sizes
    }
    // Step k of ray i in the hand frame of clip c; inside box c with a margin
    // (negative: near it).
    auto in_box = [&](int i, int k, int c, double margin, double q[3]) {
      q[0] = x[i] + u[k] * ray[0];
      q[1] = y[i] + u[k] * ray[1];
      q[2] = z[i] + u[k] * ray[2];
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        const double hq =
            R[c][a][0] * (q[0] - s[0]) + R[c][a][1] * (q[1] - s[1]) + R[c][a][2] * (q[2] - s[2]);
        in = in && hq > clips[c].elo[a] + margin && hq < clips[c].ehi[a] - margin;
      }
      return in;
    };
    const size_t nvox = static_cast<size_t>(j.dims[0]) * j.dims[1] * j.dims[2];
    std::vector<int32_t> scratch((2 + K) * n + 16);
    for (uint8_t slot : {0, 1}) {
      j.slot = slot;
      // Slot 1 starts from a random mix of 0, 1 and 2 (a second camera).
      std::vector<uint8_t> start(nvox + 1, 0);  // + 1 slack byte
      if (slot == 1)
        for (size_t v = 0; v < nvox; ++v) start[v] = static_cast<uint8_t>(rng() % 3);
      std::vector<uint8_t> want = start;
      ref.mark_rays(j, want.data(), scratch.data());
      if (n > 100) EXPECT_NE(want, start) << "no voxel marked: the test data miss the box";
      EXPECT_EQ(want[nvox], 0) << "the slack byte is left 0";
      // The definition: per ray, every step from the first to the last one
      // inside any clip box is marked, and no voxel but those (up to the
      // float rounding of the clip, here 1e-4 m of slack either way).
      // (Odd n claim a ray parallel to a face: there the clip differs.)
      std::vector<char> allowed(nvox, 0);
      auto voxel_of = [&](const double q[3], size_t& v) {
        int c[3];
        for (int a = 0; a < 3; ++a) {
          c[a] = static_cast<int>(q[a] * j.inv_h) - j.lat_lo[a];
          if (c[a] < 0 || c[a] >= j.dims[a]) return false;
        }
        v = (static_cast<size_t>(c[2]) * j.dims[1] + c[1]) * j.dims[0] + c[0];
        return true;
      };
      // Ray i's hull: its first and last step inside a box (margin as in_box).
      auto hull = [&](int i, double margin, int& first, int& last) {
        first = K;
        last = -1;
        for (int k = 0; k < K; ++k)
          for (int c = 0; c < nclips; ++c) {
            double q[3];
            if (!in_box(i, k, c, margin, q)) continue;
            first = std::min(first, k);
            last = std::max(last, k);
          }
      };
      for (int i = 0; i < (n % 2 ? 0 : n); ++i) {
        int first, last;  // the hull of the steps near a box
        hull(i, -1e-4, first, last);
        for (int k = first; k <= last; ++k) {
          double q[3];
          in_box(i, k, 0, 0, q);
          size_t v;
          ASSERT_TRUE(voxel_of(q, v)) << "the test's box is too small";
          allowed[v] = 1;
        }
      }
      if (slot == 0 && n % 2 == 0)
        for (size_t v = 0; v < nvox; ++v)
          ASSERT_TRUE(want[v] == 0 || allowed[v])
              << "n " << n << " voxel " << v << " marked by no step near the boxes";
      for (int i = 0; i < (n % 2 ? 0 : n); ++i) {
        int first, last;  // the hull of the steps well inside a box
        hull(i, 1e-4, first, last);
        for (int k = first; k <= last; ++k) {
          double q[3];
          in_box(i, k, 0, 0, q);
          size_t v;
          if (!voxel_of(q, v)) continue;
          const uint8_t expect = slot == 0 ? 1 : (start[v] == 1 ? 2 : start[v]);
          ASSERT_EQ(want[v], expect) << "n " << n << " ray " << i << " step " << k;
        }
      }
      for (Isa isa : simd_isas()) {
        std::vector<uint8_t> got = start;
        grasp_detail::occlusion_kernels(isa).mark_rays(j, got.data(), scratch.data());
        EXPECT_EQ(got, want) << isa_name(isa) << " n " << n << " slot " << int(slot);
      }
    }
  }
}

TEST(OcclusionKernels, ListVoxelsSameOnEveryIsaAndAsDefined) {
  std::mt19937 rng(test_seed() + 3);
  const OcclusionKernels& ref = grasp_detail::occlusion_kernels(Isa::Scalar);
  for (int n : {0, 1, 7, 63, 64, 65, 1000, 50377}) {
    for (uint8_t want : {1, 2}) {
      // Sparse streaks of marks 0..2 (and whole empty chunks).
      std::vector<uint8_t> box(n + 1, 0);
      for (int i = 0; i < n; ++i)
        if (rng() % 7 == 0 || (i / 64) % 5 == 1) box[i] = static_cast<uint8_t>(rng() % 3);
      std::vector<int32_t> def;
      for (int i = 0; i < n; ++i)
        if (box[i] == want) def.push_back(i);
      std::vector<uint8_t> vw = box;
      std::vector<int32_t> list(n + 64, -1);
      const int c = ref.list_voxels(vw.data(), n, want, list.data());
      ASSERT_EQ(c, static_cast<int>(def.size())) << "n " << n;
      EXPECT_EQ(std::vector<int32_t>(list.begin(), list.begin() + c), def) << "n " << n;
      EXPECT_EQ(vw, std::vector<uint8_t>(n + 1, 0)) << "the box is reset";
      for (Isa isa : simd_isas()) {
        std::vector<uint8_t> vg = box;
        std::vector<int32_t> got(n + 64, -1);
        const int cg =
            grasp_detail::occlusion_kernels(isa).list_voxels(vg.data(), n, want, got.data());
        ASSERT_EQ(cg, c) << isa_name(isa) << " n " << n;
        EXPECT_EQ(std::vector<int32_t>(got.begin(), got.begin() + c), def) << isa_name(isa);
        EXPECT_EQ(vg, vw) << isa_name(isa);
      }
    }
  }
}

TEST(OcclusionKernels, CornersJitterAndPlaneSameOnEveryIsa) {
  std::mt19937 rng(test_seed() + 1);
  const OcclusionKernels& ref = grasp_detail::occlusion_kernels(Isa::Scalar);
  std::vector<float> table(64);
  std::normal_distribution<float> normal(0, 1);
  for (auto& t : table) t = normal(rng);
  for (int n : {1, 5, 17, 640, 3001, 20001}) {
    grasp_detail::LatticeJob lj{};
    lj.dims[0] = 61;  // odd sizes
    lj.dims[1] = 57;
    lj.dims[2] = 63;
    // Distinct box indices in random order (a list of occluded voxels).
    const int nbox = lj.dims[0] * lj.dims[1] * lj.dims[2];
    std::vector<int32_t> all(nbox);
    for (int v = 0; v < nbox; ++v) all[v] = v;
    std::shuffle(all.begin(), all.end(), rng);
    const std::vector<int32_t> idx(all.begin(), all.begin() + n);
    lj.idx = idx.data();
    lj.n = n;
    lj.lat_lo[0] = 70;
    lj.lat_lo[1] = -80;
    lj.lat_lo[2] = 140;
    lj.s[0] = 0.3015;  // the box centre
    lj.s[1] = -0.1545;
    lj.s[2] = 0.5145;
    lj.h = 0.003;
    // The lattice: integer division of the box index, the key, the corner
    // relative to the sample.
    std::vector<double> d(3 * n);
    std::vector<uint64_t> key(n);
    ref.lattice(lj, {d.data(), d.data() + n, d.data() + 2 * n, key.data()});
    for (int i = 0; i < n; ++i) {
      const int d01 = lj.dims[0] * lj.dims[1];
      const int gz = idx[i] / d01 + lj.lat_lo[2];
      const int gy = idx[i] % d01 / lj.dims[0] + lj.lat_lo[1];
      const int gx = idx[i] % lj.dims[0] + lj.lat_lo[0];
      ASSERT_EQ(key[i], (uint64_t(uint32_t(gx)) << 42) ^ (uint64_t(uint32_t(gy)) << 21) ^
                            uint64_t(uint32_t(gz)))
          << i;
      ASSERT_EQ(d[i], gx * lj.h - lj.s[0]) << i;
      ASSERT_EQ(d[n + i], gy * lj.h - lj.s[1]) << i;
      ASSERT_EQ(d[2 * n + i], gz * lj.h - lj.s[2]) << i;
    }
    // Two realizations' quantiles from one hash (bits 63..54 and 53..44).
    std::vector<uint64_t> hash(n);
    ref.hashes(key.data(), n, 0x9e3779b97f4a7c15ull, hash.data());
    std::vector<float> q0(n), q1(n);
    ref.quantiles(hash.data(), n, 58, table.data(), q0.data());
    ref.quantiles(hash.data(), n, 48, table.data(), q1.data());
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(q0[i], table[(hash[i] >> 58) & 63]) << i;
      ASSERT_EQ(q1[i], table[(hash[i] >> 48) & 63]) << i;
    }
    for (Isa isa : simd_isas()) {
      const OcclusionKernels& k = grasp_detail::occlusion_kernels(isa);
      std::vector<double> gd(3 * n);
      std::vector<uint64_t> gk(n), gh(n);
      k.lattice(lj, {gd.data(), gd.data() + n, gd.data() + 2 * n, gk.data()});
      EXPECT_EQ(std::memcmp(gd.data(), d.data(), sizeof(double) * 3 * n), 0) << isa_name(isa);
      EXPECT_EQ(gk, key) << isa_name(isa);
      k.hashes(key.data(), n, 0x9e3779b97f4a7c15ull, gh.data());
      EXPECT_EQ(gh, hash) << isa_name(isa);
      std::vector<float> g0(n);
      k.quantiles(hash.data(), n, 48, table.data(), g0.data());
      EXPECT_EQ(std::memcmp(g0.data(), q1.data(), sizeof(float) * n), 0) << isa_name(isa);
    }
    // The corners: in the hand frame (double, handed on in float), kept
    // when inside [rlo, rhi], with their quantiles (or their keys).
    grasp_detail::VoxelJob vj{};
    vj.dx = d.data();
    vj.dy = d.data() + n;
    vj.dz = d.data() + 2 * n;
    const float* qs[2] = {q0.data(), q1.data()};
    vj.g = qs;
    vj.ng = 2;
    vj.n = n;
    random_rotation(rng, vj.R);
    for (int a = 0; a < 3; ++a) {
      vj.rlo[a] = -0.03 - 0.01 * a;
      vj.rhi[a] = 0.035 + 0.005 * a;
    }
    std::vector<float> wx, wy, wz, wg0, wg1;
    std::vector<uint64_t> wkey;
    for (int i = 0; i < n; ++i) {
      const double di[3] = {d[i], d[n + i], d[2 * n + i]};
      double c[3];
      for (int a = 0; a < 3; ++a) {
        const double p0 = vj.R[a][0] * di[0], p1 = vj.R[a][1] * di[1], p2 = vj.R[a][2] * di[2];
        c[a] = p0 + p1 + p2;
      }
      bool keep = true;
      for (int a = 0; a < 3; ++a) keep = keep && c[a] >= vj.rlo[a] && c[a] <= vj.rhi[a];
      if (!keep) continue;
      wx.push_back(static_cast<float>(c[0]));
      wy.push_back(static_cast<float>(c[1]));
      wz.push_back(static_cast<float>(c[2]));
      wg0.push_back(q0[i]);
      wg1.push_back(q1[i]);
      wkey.push_back(key[i]);
    }
    if (n > 100) EXPECT_GT(wx.size(), 0u) << "no corner kept: the test data miss the box";
    if (n > 100) EXPECT_LT(wx.size(), size_t(n)) << "every corner kept: the box test is idle";
    if (n > 10000) EXPECT_GT(n, 3 * grasp_detail::kCornerRun) << "several runs";
    std::vector<float> hx(n), hy(n), hz(n), g0(n), g1(n);
    std::vector<int32_t> keep(grasp_detail::kCornerRun);
    float* gs[2] = {g0.data(), g1.data()};
    const int kept = ref.corners(vj, {hx.data(), hy.data(), hz.data(), gs, nullptr, keep.data()});
    ASSERT_EQ(kept, static_cast<int>(wx.size()));
    for (int i = 0; i < kept; ++i) {
      ASSERT_EQ(hx[i], wx[i]) << i;
      ASSERT_EQ(hy[i], wy[i]) << i;
      ASSERT_EQ(hz[i], wz[i]) << i;
      ASSERT_EQ(g0[i], wg0[i]) << i;
      ASSERT_EQ(g1[i], wg1[i]) << i;
    }
    // The same voxels with their keys instead of quantiles.
    grasp_detail::VoxelJob vk = vj;
    vk.key = key.data();
    vk.ng = 0;
    std::vector<float> kx(n), ky(n), kz(n);
    std::vector<uint64_t> kk(n);
    ASSERT_EQ(ref.corners(vk, {kx.data(), ky.data(), kz.data(), nullptr, kk.data(), keep.data()}),
              kept);
    EXPECT_EQ(std::vector<uint64_t>(kk.begin(), kk.begin() + kept), wkey);
    EXPECT_EQ(std::memcmp(kx.data(), hx.data(), 4 * kept), 0);
    for (Isa isa : simd_isas()) {
      const OcclusionKernels& k = grasp_detail::occlusion_kernels(isa);
      std::vector<float> gx(n), gy(n), gz(n), a0(n), a1(n);
      float* ga[2] = {a0.data(), a1.data()};
      const int got = k.corners(vj, {gx.data(), gy.data(), gz.data(), ga, nullptr, keep.data()});
      ASSERT_EQ(got, kept) << isa_name(isa);
      EXPECT_EQ(std::memcmp(gx.data(), hx.data(), 4 * kept), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(gy.data(), hy.data(), 4 * kept), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(gz.data(), hz.data(), 4 * kept), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(a0.data(), g0.data(), 4 * kept), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(a1.data(), g1.data(), 4 * kept), 0) << isa_name(isa);
      std::vector<uint64_t> gk(n);
      ASSERT_EQ(k.corners(vk, {gx.data(), gy.data(), gz.data(), nullptr, gk.data(), keep.data()}),
                kept);
      EXPECT_EQ(std::vector<uint64_t>(gk.begin(), gk.begin() + kept), wkey) << isa_name(isa);
    }
    if (kept == 0) continue;
    JitterJob j{};
    j.hx = hx.data();
    j.hy = hy.data();
    j.hz = hz.data();
    j.g = g0.data();
    j.n = kept;
    for (int a = 0; a < 3; ++a)
      j.jh[a] = static_cast<float>(0.0009 * (vj.R[a][0] + vj.R[a][1] + vj.R[a][2]));
    j.x0 = -0.02f;
    j.x1 = 0.04f;
    j.y0 = -0.05f;
    j.y1 = 0.05f;
    j.z0 = -0.02f;
    j.z1 = 0.02f;
    j.size = 60;
    j.k0 = 60 / 0.06f;
    j.k1 = 60 / 0.10f;
    j.k2 = 60 / 0.04f;
    j.iu0 = 1 / 0.06f;
    j.iu1 = 1 / 0.10f;
    j.iu2 = 1 / 0.04f;
    j.scale = std::ldexp(1.0f, 24);
    j.unit = uint64_t{1} << 48;
    const int cells = 60 * 60;
    struct Buffers {
      std::vector<uint64_t> acc[3];
      std::vector<uint64_t> e0, e1, e2;
      int32_t range[7];
      Buffers() {
        const int B = grasp_detail::kJitterBlock;
        for (auto& a : acc) a.assign(60 * 60 + 16, 0);
        for (auto* v : {&e0, &e1, &e2}) v->resize(B);
      }
      JitterOut out() {
        return {
            {acc[0].data(), acc[1].data(), acc[2].data()}, e0.data(), e1.data(), e2.data(), range};
      }
      // The image cells (the 16 dummy cells past them collect the corners
      // outside the cuboid).
      std::vector<uint64_t> cells(int p) const {
        return std::vector<uint64_t>(acc[p].begin(), acc[p].begin() + 60 * 60);
      }
    };
    // The definition, point by point in float: shift, cuboid test, cells,
    // values truncated to 2^-24.
    std::vector<uint64_t> def[3];
    for (auto& a : def) a.assign(cells, 0);
    int def_range[7] = {60, -1, 60, -1, 60, -1, 0};
    for (int i = 0; i < kept; ++i) {
      const float g = g0[i];
      const float q[3] = {hx[i] + g * j.jh[0], hy[i] + g * j.jh[1], hz[i] + g * j.jh[2]};
      const bool in =
          q[0] > j.x0 && q[0] < j.x1 && q[1] > j.y0 && q[1] < j.y1 && q[2] > j.z0 && q[2] < j.z1;
      if (!in) continue;
      const float e[3] = {q[0] - j.x0, q[1] - j.y0, q[2] - j.z0};
      const int c[3] = {std::min(int(e[0] * j.k0), 59), std::min(int(e[1] * j.k1), 59),
                        std::min(int(e[2] * j.k2), 59)};
      const int cell[3] = {(59 - c[0]) * 60 + c[1], (59 - c[2]) * 60 + c[1],
                           (59 - c[2]) * 60 + c[0]};
      const float v[3] = {e[2] * j.iu2, e[0] * j.iu0, e[1] * j.iu1};
      for (int p = 0; p < 3; ++p)
        def[p][cell[p]] += j.unit + static_cast<uint64_t>(std::trunc(v[p] * j.scale));
      for (int a = 0; a < 3; ++a) {
        def_range[2 * a] = std::min(def_range[2 * a], c[a]);
        def_range[2 * a + 1] = std::max(def_range[2 * a + 1], c[a]);
      }
      ++def_range[6];
    }
    if (n > 100) EXPECT_GT(def_range[6], 0);
    if (n > 10000) EXPECT_GT(kept, 3 * grasp_detail::kJitterBlock) << "several blocks";
    Buffers want;
    ref.jitter(j, want.out());
    EXPECT_EQ(std::vector<int32_t>(want.range, want.range + 7),
              std::vector<int32_t>(def_range, def_range + 7));
    for (int p = 0; p < 3; ++p) EXPECT_EQ(want.cells(p), def[p]) << "projection " << p;
    for (Isa isa : simd_isas()) {
      Buffers got;
      grasp_detail::occlusion_kernels(isa).jitter(j, got.out());
      EXPECT_EQ(std::vector<int32_t>(got.range, got.range + 7),
                std::vector<int32_t>(want.range, want.range + 7));
      for (int p = 0; p < 3; ++p)
        EXPECT_EQ(got.cells(p), want.cells(p)) << isa_name(isa) << " projection " << p;
    }
  }
  // The plane: random packed counts and sums in a box with odd sizes.
  const int S = 60, P = S + 2, shift = 45;
  const double inv_scale = std::ldexp(1.0, -26);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<uint64_t> acc(S * S, 0);
    const int r0 = trial, r1 = S - 1 - 3 * trial, c0 = 2 * trial + 1, c1 = S - 2 - trial;
    for (int y = r0; y <= r1; ++y)
      for (int x = c0; x <= c1; ++x)
        if (rng() % 3) {
          const uint64_t c = 1 + rng() % 5;
          const uint64_t sum = c * (rng() % (uint64_t{1} << 26));
          acc[y * S + x] = (c << shift) + sum;
        }
    // The definition: top = largest mean; a cell with points gets top - mean.
    std::vector<float> mean(S * S, 0.f);
    float top = 0;
    for (int c = 0; c < S * S; ++c) {
      if (!acc[c]) continue;
      // Float count and sum (rounded once from the exact integers), float division.
      const float sum = static_cast<float>(double(acc[c] & ((uint64_t{1} << shift) - 1)));
      const float count = static_cast<float>(double(acc[c] >> shift));
      mean[c] = sum / count * static_cast<float>(inv_scale);
      top = std::max(top, mean[c]);
    }
    std::vector<float> def(P * P, 0.f);
    float most = 0;
    for (int c = 0; c < S * S; ++c)
      if (acc[c]) {
        def[(c / S + 1) * P + c % S + 1] = top - mean[c];
        most = std::max(most, top - mean[c]);
      }
    std::vector<uint64_t> aw = acc;
    std::vector<float> want(P * P, 0.f);
    std::vector<float> scratch(S * S);
    const float mw = ref.occlusion_plane(aw.data(), shift, inv_scale, S, r0, r1, c0, c1,
                                         want.data(), scratch.data());
    EXPECT_EQ(mw, most);
    EXPECT_GT(most, 0.f);
    EXPECT_EQ(std::memcmp(def.data(), want.data(), sizeof(float) * P * P), 0);
    EXPECT_EQ(aw, std::vector<uint64_t>(S * S, 0));
    for (Isa isa : simd_isas()) {
      std::vector<uint64_t> ag = acc;
      std::vector<float> got(P * P, 0.f);
      const float mg = grasp_detail::occlusion_kernels(isa).occlusion_plane(
          ag.data(), shift, inv_scale, S, r0, r1, c0, c1, got.data(), scratch.data());
      EXPECT_EQ(mg, mw) << isa_name(isa);
      EXPECT_EQ(std::memcmp(got.data(), want.data(), sizeof(float) * P * P), 0) << isa_name(isa);
      EXPECT_EQ(ag, aw);
    }
  }
}

TEST(OcclusionKernels, Median3SameOnEveryIsaAndAsDefined) {
  std::mt19937 rng(test_seed() + 2);
  const OcclusionKernels& ref = grasp_detail::occlusion_kernels(Isa::Scalar);
  for (int n : {1, 7, 61, 3600, 3601}) {
    std::vector<float> a(n), b(n), c(n), want(n);
    for (int i = 0; i < n; ++i) {
      // Few distinct values, so ties (and zeros of both signs) are common.
      const float pick[5] = {0.f, -0.f, 17.f, 128.f, 255.f};
      a[i] = pick[rng() % 5];
      b[i] = pick[rng() % 5];
      c[i] = rng() % 2 ? pick[rng() % 5] : static_cast<float>(rng() % 256);
    }
    ref.median3(a.data(), b.data(), c.data(), n, want.data());
    for (int i = 0; i < n; ++i) {
      const float d = std::max(std::min(a[i], b[i]), std::min(std::max(a[i], b[i]), c[i]));
      ASSERT_EQ(std::memcmp(&want[i], &d, sizeof d), 0) << i;
    }
    for (Isa isa : simd_isas()) {
      std::vector<float> got(n);
      grasp_detail::occlusion_kernels(isa).median3(a.data(), b.data(), c.data(), n, got.data());
      EXPECT_EQ(std::memcmp(got.data(), want.data(), sizeof(float) * n), 0) << isa_name(isa);
    }
  }
}

}  // namespace
}  // namespace dome::test
