// The occlusion kernels (encoders/occlusion_kernels.inc) compiled for AVX2
// and AVX-512 give the same bits as the baseline build, on random data of odd
// sizes (the paths the CPU lacks are skipped).
#include "dome/encoders/occlusion_kernels.hpp"

#include <gtest/gtest.h>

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
    double R[3][3];
    random_rotation(rng, R);
    const int K = 33;
    std::vector<double> u(K + 16);  // + 16 padding entries (RayJob::u)
    for (int k = 0; k < K + 16; ++k) u[k] = (std::min(k, K - 1) + 0.5) / K;
    RayJob j{};
    j.x = x.data();
    j.y = y.data();
    j.z = z.data();
    j.n = n;
    const double ray[3] = {0.03, -0.06, 0.075};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) j.R[a][b] = static_cast<float>(R[a][b]);
      j.s[a] = static_cast<float>(s[a]);
      j.ray[a] = ray[a];
      j.ray_h[a] = static_cast<float>(R[a][0] * ray[0] + R[a][1] * ray[1] + R[a][2] * ray[2]);
      j.elo[a] = -0.04f;
      j.ehi[a] = 0.05f;
    }
    j.ray_h[1] = n % 2 ? 0.f : j.ray_h[1];  // a ray parallel to a face
    j.inv_h = 1 / 0.003;
    j.u = u.data();
    j.steps = K;
    for (int a = 0; a < 3; ++a) {
      j.lat_lo[a] = static_cast<int>(std::floor((s[a] - 0.12) / 0.003));
      j.dims[a] = 83 + a;  // odd sizes
    }
    const size_t nvox = static_cast<size_t>(j.dims[0]) * j.dims[1] * j.dims[2];
    std::vector<int32_t> scratch(2 * n + K + 16);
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
      for (Isa isa : simd_isas()) {
        std::vector<uint8_t> got = start;
        grasp_detail::occlusion_kernels(isa).mark_rays(j, got.data(), scratch.data());
        EXPECT_EQ(got, want) << isa_name(isa) << " n " << n << " slot " << int(slot);
      }
    }
  }
}

TEST(OcclusionKernels, CornersJitterAndPlaneSameOnEveryIsa) {
  std::mt19937 rng(test_seed() + 1);
  const OcclusionKernels& ref = grasp_detail::occlusion_kernels(Isa::Scalar);
  std::vector<double> table(1024);
  std::normal_distribution<double> normal(0, 1);
  for (auto& t : table) t = normal(rng);
  for (int n : {1, 5, 17, 640, 3001}) {
    std::vector<int32_t> ix(n), iy(n), iz(n);
    std::uniform_int_distribution<int> lat(0, 60);
    for (int i = 0; i < n; ++i) {
      ix[i] = lat(rng);
      iy[i] = lat(rng);
      iz[i] = lat(rng);
    }
    grasp_detail::VoxelJob vj{};
    vj.ix = ix.data();
    vj.iy = iy.data();
    vj.iz = iz.data();
    vj.n = n;
    vj.lat_lo[0] = 70;
    vj.lat_lo[1] = -80;
    vj.lat_lo[2] = 140;
    random_rotation(rng, vj.R);
    vj.s[0] = 0.3;
    vj.s[1] = -0.15;
    vj.s[2] = 0.51;
    vj.h = 0.003;
    std::vector<double> hx(n), hy(n), hz(n);
    std::vector<uint64_t> key(n);
    ref.corners(vj, {hx.data(), hy.data(), hz.data(), key.data()});
    for (Isa isa : simd_isas()) {
      std::vector<double> gx(n), gy(n), gz(n);
      std::vector<uint64_t> gk(n);
      grasp_detail::occlusion_kernels(isa).corners(vj,
                                                   {gx.data(), gy.data(), gz.data(), gk.data()});
      EXPECT_EQ(std::memcmp(gx.data(), hx.data(), 8 * n), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(gy.data(), hy.data(), 8 * n), 0) << isa_name(isa);
      EXPECT_EQ(std::memcmp(gz.data(), hz.data(), 8 * n), 0) << isa_name(isa);
      EXPECT_EQ(gk, key) << isa_name(isa);
    }
    JitterJob j{};
    j.hx = hx.data();
    j.hy = hy.data();
    j.hz = hz.data();
    j.key = key.data();
    j.n = n;
    for (int a = 0; a < 3; ++a) j.jh[a] = 0.0009 * (vj.R[a][0] + vj.R[a][1] + vj.R[a][2]);
    j.table = table.data();
    j.salt = 0x9e3779b97f4a7c15ull * 2;
    j.x0 = -0.02;
    j.x1 = 0.04;
    j.y0 = -0.05;
    j.y1 = 0.05;
    j.z0 = -0.02;
    j.z1 = 0.02;
    j.size = 60;
    j.k0 = 60 / 0.06;
    j.k1 = 60 / 0.10;
    j.k2 = 60 / 0.04;
    j.iu0 = 1 / 0.06;
    j.iu1 = 1 / 0.10;
    j.iu2 = 1 / 0.04;
    struct Buffers {
      std::vector<int32_t> q0, q1, q2, c0, c1, c2;
      std::vector<double> v0, v1, v2, g;
      int32_t range[7];
      explicit Buffers(int n)
          : q0(n), q1(n), q2(n), c0(n), c1(n), c2(n), v0(n), v1(n), v2(n), g(n) {}
      JitterOut out() {
        return {q0.data(), q1.data(), q2.data(), v0.data(), v1.data(), v2.data(),
                c0.data(), c1.data(), c2.data(), g.data(),  range};
      }
    };
    Buffers want(n);
    ref.jitter(j, want.out());
    const int dummy = 60 * 60;
    int inside = 0;
    for (int i = 0; i < n; ++i) {
      inside += want.q0[i] < dummy;
      EXPECT_EQ(want.q0[i] < dummy, want.q1[i] < dummy);
      EXPECT_LT(want.q2[i], dummy + 16);
    }
    EXPECT_EQ(want.range[6], inside);
    if (n > 100) EXPECT_GT(inside, 0);
    for (Isa isa : simd_isas()) {
      Buffers got(n);
      grasp_detail::occlusion_kernels(isa).jitter(j, got.out());
      EXPECT_EQ(std::vector<int32_t>(got.range, got.range + 7),
                std::vector<int32_t>(want.range, want.range + 7));
      for (int i = 0; i < n; ++i) {
        SCOPED_TRACE(std::string(isa_name(isa)) + " voxel " + std::to_string(i));
        ASSERT_EQ(got.q0[i], want.q0[i]);
        ASSERT_EQ(got.q1[i], want.q1[i]);
        ASSERT_EQ(got.q2[i], want.q2[i]);
        if (want.q0[i] >= dummy) continue;  // the values of outside points are unused
        ASSERT_EQ(std::memcmp(&got.v0[i], &want.v0[i], 8), 0);
        ASSERT_EQ(std::memcmp(&got.v1[i], &want.v1[i], 8), 0);
        ASSERT_EQ(std::memcmp(&got.v2[i], &want.v2[i], 8), 0);
      }
    }
  }
  // The plane: random counts and sums in a box with odd sizes.
  const int S = 60, P = S + 2;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<uint32_t> cnt(S * S, 0);
    std::vector<double> sum(S * S, 0.0);
    const int r0 = trial, r1 = S - 1 - 3 * trial, c0 = 2 * trial + 1, c1 = S - 2 - trial;
    for (int y = r0; y <= r1; ++y)
      for (int x = c0; x <= c1; ++x)
        if (rng() % 3) {
          cnt[y * S + x] = 1 + rng() % 5;
          sum[y * S + x] = cnt[y * S + x] * std::uniform_real_distribution<double>(0, 1)(rng);
        }
    std::vector<uint32_t> cw = cnt;
    std::vector<double> sw = sum;
    std::vector<float> want(P * P, 0.f);
    const float mw = ref.occlusion_plane(cw.data(), sw.data(), S, r0, r1, c0, c1, want.data());
    float top = 0;
    for (float v : want) top = std::max(top, v);
    EXPECT_EQ(mw, top);
    EXPECT_GT(top, 0.f);
    EXPECT_EQ(cw, std::vector<uint32_t>(S * S, 0));
    for (Isa isa : simd_isas()) {
      std::vector<uint32_t> cg = cnt;
      std::vector<double> sg = sum;
      std::vector<float> got(P * P, 0.f);
      const float mg = grasp_detail::occlusion_kernels(isa).occlusion_plane(
          cg.data(), sg.data(), S, r0, r1, c0, c1, got.data());
      EXPECT_EQ(mg, mw) << isa_name(isa);
      EXPECT_EQ(std::memcmp(got.data(), want.data(), sizeof(float) * P * P), 0) << isa_name(isa);
      EXPECT_EQ(cg, cw);
    }
  }
}

}  // namespace
}  // namespace dome::test
