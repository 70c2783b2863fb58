// The finish kernels (the normal channels' values of the cells' winners, the
// mean heights) on every instruction set against their scalar definitions,
// bit for bit, on random data of odd lengths.
#include "dome/encoders/finish_kernels.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "test_util.hpp"

namespace dome::test {
namespace {

TEST(FinishKernels, NormalValuesMatchDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 17);
  std::normal_distribution<float> g;
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  for (int n : {0, 1, 3, 7, 8, 9, 15, 16, 17, 100, 1001}) {
    const int points = 50 + static_cast<int>(rng() % 500);
    std::vector<float> nx(points), ny(points), nz(points);
    for (int i = 0; i < points; ++i) {
      Eigen::Vector3f v(g(rng), g(rng), g(rng));
      v.normalize();
      nx[i] = v.x(), ny[i] = v.y(), nz[i] = v.z();
    }
    const Eigen::Matrix3d rot =
        Eigen::Quaterniond(Eigen::Vector4d::Random()).normalized().toRotationMatrix();
    double R[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R[r][c] = rot(r, c);
    std::vector<uint32_t> win(n);
    for (auto& w : win) w = rng() % points;
    // The definition.
    std::vector<float> want[3];
    float top = 0;
    for (int k = 0; k < 3; ++k) want[k].resize(n);
    for (int t = 0; t < n; ++t) {
      const double x = nx[win[t]], y = ny[win[t]], z = nz[win[t]];
      for (int k = 0; k < 3; ++k) {
        const double d = R[k][0] * x + R[k][1] * y;
        want[k][t] = static_cast<float>(std::fabs(d + R[k][2] * z));
        top = std::max(top, want[k][t]);
      }
    }
    for (Isa isa : isas) {
      std::vector<float> m[3];
      for (auto& v : m) v.assign(n + 1, -1.f);
      const float got = grasp_detail::finish_kernels(isa).normal_values(
          win.data(), n, nx.data(), ny.data(), nz.data(), R, m[0].data(), m[1].data(), m[2].data());
      EXPECT_EQ(got, top) << isa_name(isa) << " n " << n;
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(m[k][n], -1.f) << "wrote past the end";
        m[k].pop_back();
        EXPECT_EQ(m[k], want[k]) << isa_name(isa) << " n " << n << " channel " << k;
      }
    }
  }
}

TEST(FinishKernels, HeightValuesMatchDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 23);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  for (int n : {0, 1, 3, 4, 5, 7, 8, 9, 17, 100, 1001}) {
    std::vector<double> hsum(n);
    std::vector<uint32_t> count(n);
    std::vector<float> want(n);
    float top = 0;
    for (int t = 0; t < n; ++t) {
      count[t] = 1 + rng() % 40;
      hsum[t] = count[t] * std::uniform_real_distribution<double>(0, 1)(rng);
      want[t] = 1.f - static_cast<float>(hsum[t] / count[t]);
      top = std::max(top, want[t]);
    }
    for (Isa isa : isas) {
      std::vector<float> got(n + 1, -1.f);
      EXPECT_EQ(
          grasp_detail::finish_kernels(isa).height_values(hsum.data(), count.data(), n, got.data()),
          top)
          << isa_name(isa) << " n " << n;
      EXPECT_EQ(got[n], -1.f) << "wrote past the end";
      got.pop_back();
      EXPECT_EQ(got, want) << isa_name(isa) << " n " << n;
    }
  }
}

}  // namespace
}  // namespace dome::test
