// The opt-in BF16 convolution: the rounding definition, the AVX-512 BF16
// kernel against its reference twin (bf16-rounded operands summed in double),
// and whole networks in bf16 against fp32 (close values, same rankings,
// deterministic across threads and batch splits). Skipped on CPUs without
// avx512_bf16.
#include "dome/engine/kernels/bf16.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

#define REQUIRE_BF16()                                                   \
  do {                                                                   \
    if (!simd::bf16_supported() || !cpu_supports(Isa::Avx512))           \
      GTEST_SKIP() << "this CPU has no avx512_bf16; the path is unused"; \
  } while (0)

float from_bits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

TEST(Bf16, RoundsToNearestEven) {
  EXPECT_EQ(simd::bf16_bits(1.0f), 0x3f80);
  EXPECT_EQ(simd::bf16_bits(-2.0f), 0xc000);
  // Halfway between 1 and the next bf16 (1 + 2^-7): ties to the even one, 1.
  EXPECT_EQ(simd::bf16_bits(1.0f + std::ldexp(1.0f, -8)), 0x3f80);
  // Halfway above an odd one rounds up to even.
  EXPECT_EQ(simd::bf16_bits(1.0f + 3 * std::ldexp(1.0f, -8)), 0x3f82);
  EXPECT_EQ(simd::bf16_bits(1.0f + std::ldexp(1.0f, -8) + std::ldexp(1.0f, -20)), 0x3f81);
  EXPECT_TRUE(std::isnan(simd::bf16_round(std::nanf(""))));
  EXPECT_TRUE(std::isnan(simd::bf16_round(from_bits(0x7f800001u))));  // low-payload NaN
  EXPECT_EQ(simd::bf16_round(INFINITY), INFINITY);
  EXPECT_EQ(simd::bf16_round(0.0f), 0.0f);
  std::mt19937 rng(test::test_seed());
  std::uniform_real_distribution<float> u(-100.f, 100.f);
  for (int i = 0; i < 1000; ++i) {
    const float x = u(rng), r = simd::bf16_round(x);
    EXPECT_LE(std::fabs(r - x), std::fabs(x) * std::ldexp(1.0f, -8)) << x;
  }
}

// The kernel against the twin: same operands (bf16-rounded), sums in double.
void check_kernel(int C, int H, int O, int K, uint32_t seed) {
  std::mt19937 rng(seed);
  const int W = H, OH = H - K + 1, Q = simd::conv_tile_q(O), groups = (O + Q - 1) / Q;
  Tensor in({C, H, W}), w({O, C, K, K});
  test::fill_uniform(in, rng, 0.f, 4.f);
  test::fill_uniform(w, rng, -0.2f, 0.2f);
  simd::ConvGeom g{};
  g.C = C;
  g.H = H;
  g.W = W;
  g.K = K;
  g.OH = g.OW = OH;
  g.Q = Q;
  g.groups = groups;
  g.nvec = ((OH - 1) * W + OH + 15) / 16;
  g.cstride = g.nvec * 16;
  const int pairs = (C + 1) / 2;
  std::vector<uint32_t> packed(static_cast<size_t>(groups) * pairs * K * K * Q);
  simd::pack_conv_bf16(w.data(), O, C, K, Q, packed.data());
  std::vector<uint32_t> p(static_cast<size_t>(pairs) * H * W + 64, 0u);
  simd::to_bf16_pairs(in.data(), C, static_cast<long>(H) * W, p.data());
  std::vector<float> flat(static_cast<size_t>(groups) * Q * g.cstride);
  simd::conv_flat_bf16(p.data(), g, packed.data(), flat.data());
  for (int o = 0; o < O; ++o)
    for (int y = 0; y < OH; ++y)
      for (int x = 0; x < OH; ++x) {
        double want = 0, mag = 0;
        for (int c = 0; c < C; ++c)
          for (int ky = 0; ky < K; ++ky)
            for (int kx = 0; kx < K; ++kx) {
              const double t =
                  double(simd::bf16_round(in[(static_cast<size_t>(c) * H + y + ky) * W + x + kx])) *
                  simd::bf16_round(w[((static_cast<size_t>(o) * C + c) * K + ky) * K + kx]);
              want += t;
              mag += std::fabs(t);
            }
        const float got = flat[static_cast<size_t>(o) * g.cstride + static_cast<size_t>(y) * W + x];
        ASSERT_NEAR(got, want, 1e-5 * mag + 1e-7) << "o " << o << " y " << y << " x " << x;
      }
}

TEST(Bf16, KernelMatchesTwin) {
  REQUIRE_BF16();
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  check_kernel(20, 28, 50, 5, test::test_seed());     // conv2 of the LeNets and PSN-196
  check_kernel(3, 60, 20, 5, test::test_seed() + 1);  // conv1, odd channel count
  check_kernel(5, 13, 12, 3, test::test_seed() + 2);  // 3x3, Q = 6, short flat run
}

ModelDesc logits(ModelDesc m) {
  if (m.layers.back().type == LayerType::Sigmoid) m.layers.pop_back();
  return m;
}

// Indices of the k largest values of row r.
std::vector<int> top(const Tensor& out, int r, int k) {
  const int n = out.dim(1);
  std::vector<int> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  const float* row = out.item(r);
  std::partial_sort(idx.begin(), idx.begin() + k, idx.end(),
                    [row](int a, int b) { return row[a] > row[b]; });
  idx.resize(static_cast<size_t>(k));
  std::sort(idx.begin(), idx.end());
  return idx;
}

TEST(Bf16, NetworksAgreeWithFp32AndRankTheSame) {
  REQUIRE_BF16();
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  for (const ModelDesc& m : {logits(models::psn196(false)), models::lenet(4, false)}) {
    const WeightFile wf = random_weights(m, test::test_seed());
    Network fp(m, wf.tensors, NetworkOptions{2, Isa::Avx512, false});
    Network bf(m, wf.tensors, NetworkOptions{2, Isa::Avx512, true});
    ASSERT_FALSE(fp.bf16());
    ASSERT_TRUE(bf.bf16());
    // Height-map-like inputs: smooth ramps 0..255 with noise.
    Tensor in({64, m.input[0], 60, 60});
    std::mt19937 rng(test::test_seed());
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int n = 0; n < 64; ++n) {
      const float a = u(rng), b = u(rng);
      for (int c = 0; c < m.input[0]; ++c)
        for (int i = 0; i < 3600; ++i)
          in.item(n)[c * 3600 + i] =
              255.f * (0.5f * a * (i % 60) / 60 + 0.3f * b * (i / 60) / 60 + 0.2f * u(rng));
    }
    Tensor o32, o16;
    fp.run(in, o32);
    bf.run(in, o16);
    float scale = 0, worst = 0;
    for (size_t i = 0; i < o32.size(); ++i) scale = std::max(scale, std::fabs(o32[i]));
    for (size_t i = 0; i < o32.size(); ++i) worst = std::max(worst, std::fabs(o32[i] - o16[i]));
    EXPECT_LT(worst, 0.03f * scale) << m.name;
    if (m.output_size() > 2) {
      // Top-20 orientations per crop: most of them the same.
      double overlap = 0;
      for (int n = 0; n < 64; ++n) {
        const auto a = top(o32, n, 20), b = top(o16, n, 20);
        std::vector<int> both;
        std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
        overlap += both.size() / 20.0;
      }
      EXPECT_GE(overlap / 64, 0.85) << m.name;
    } else {
      int same = 0;  // the classifier's decision
      for (int n = 0; n < 64; ++n)
        same += (o32.item(n)[1] > o32.item(n)[0]) == (o16.item(n)[1] > o16.item(n)[0]);
      EXPECT_GE(same, 60) << m.name;
    }
    // Deterministic: one thread and a different batch split give the same bits.
    Network one(m, wf.tensors, NetworkOptions{1, Isa::Avx512, true});
    Tensor part({7, m.input[0], 60, 60}), o7;
    std::copy(in.item(10), in.item(17), part.data());
    one.run(part, o7);
    for (int n = 0; n < 7; ++n)
      for (int k = 0; k < m.output_size(); ++k)
        ASSERT_EQ(o7.item(n)[k], o16.item(10 + n)[k]) << m.name;
  }
}

TEST(Bf16, IgnoredOffAvx512) {
  const ModelDesc m = models::lenet(3, false);
  const WeightFile wf = random_weights(m, 1);
  for (Isa isa : {Isa::Scalar, Isa::Avx2})
    if (cpu_supports(isa))
      EXPECT_FALSE(Network(m, wf.tensors, NetworkOptions{1, isa, true}).bf16());
}

}  // namespace
}  // namespace dome
