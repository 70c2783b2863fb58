// Every SIMD kernel against its reference twin, on random shapes and data
// including odd sizes and tile edges. Runs for each ISA the CPU supports
// (skipping the others), independently of DOME_ISA.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dome/engine/kernels/reference.hpp"
#include "dome/engine/kernels/simd.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

// Tolerance for a sum of `terms` products of magnitude <= `scale`: float
// rounding grows at most linearly with the reduction length; in practice as
// its square root. 4 * eps * terms * scale bounds both summation orders.
float reduction_tolerance(long terms, float scale) { return 4.f * 1.2e-7f * terms * scale + 1e-6f; }

class SimdKernels : public testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!cpu_supports(GetParam())) GTEST_SKIP() << "CPU lacks " << isa_name(GetParam());
    ks = simd::kernel_set(GetParam());
  }
  const simd::KernelSet* ks = nullptr;
};

// Packs OIHW weights the way engine/network.cpp does.
std::vector<float> pack_conv(const Tensor& w, int O, int C, int K, int Q) {
  const int groups = (O + Q - 1) / Q;
  std::vector<float> packed(static_cast<size_t>(groups) * C * K * K * Q, 0.f);
  for (int o = 0; o < O; ++o)
    for (int c = 0; c < C; ++c)
      for (int t = 0; t < K * K; ++t)
        packed[((static_cast<size_t>(o / Q) * C + c) * K * K + t) * Q + o % Q] =
            w[(static_cast<size_t>(o) * C + c) * K * K + t];
  return packed;
}

struct ConvCase {
  int C, H, W, O, K;
  bool relu, pool;
};

void check_conv(const simd::KernelSet& ks, const ConvCase& cc, std::mt19937& rng) {
  SCOPED_TRACE(testing::Message() << "C=" << cc.C << " H=" << cc.H << " W=" << cc.W << " O=" << cc.O
                                  << " K=" << cc.K << " relu=" << cc.relu << " pool=" << cc.pool);
  Tensor in({cc.C, cc.H, cc.W}), w({cc.O, cc.C, cc.K, cc.K}), b({cc.O});
  test::fill_uniform(in, rng);
  test::fill_uniform(w, rng);
  test::fill_uniform(b, rng);
  simd::ConvGeom g{};
  g.C = cc.C;
  g.H = cc.H;
  g.W = cc.W;
  g.K = cc.K;
  g.OH = cc.H - cc.K + 1;
  g.OW = cc.W - cc.K + 1;
  g.Q = simd::conv_tile_q(cc.O);
  g.groups = (cc.O + g.Q - 1) / g.Q;
  g.nvec = ((g.OH - 1) * g.W + g.OW + ks.lanes - 1) / ks.lanes;
  g.cstride = g.nvec * ks.lanes;
  const auto packed = pack_conv(w, cc.O, cc.C, cc.K, g.Q);
  Tensor flat({g.groups * g.Q * g.cstride});
  ks.conv_flat(in.data(), g, packed.data(), flat.data());

  Tensor want({cc.O, g.OH, g.OW});
  ref::conv2d(in.data(), cc.C, cc.H, cc.W, w.data(), b.data(), cc.O, cc.K, 1, 0, want.data());
  if (cc.relu) ref::relu(want.data(), static_cast<long>(want.size()));
  const float tol = reduction_tolerance(static_cast<long>(cc.C) * cc.K * cc.K, 1.f);
  if (cc.pool) {
    const int PH = g.OH / 2, PW = g.OW / 2;
    Tensor pooled({cc.O, PH, PW}), got({cc.O, PH, PW});
    ref::maxpool(want.data(), cc.O, g.OH, g.OW, 2, 2, pooled.data());
    // The output is followed by a sentinel that must survive.
    got.fill(NAN);
    Tensor guard({cc.O * PH * PW + 64});
    guard.fill(12345.f);
    ks.pool2_bias_act(flat.data(), cc.O, g.cstride, g.W, g.OH, g.OW, b.data(), cc.relu,
                      guard.data());
    for (size_t i = 0; i < pooled.size(); ++i)
      ASSERT_NEAR(guard[i], pooled[i], tol) << "index " << i;
    for (size_t i = pooled.size(); i < guard.size(); ++i)
      ASSERT_EQ(guard[i], 12345.f) << "wrote past the end";
  } else {
    Tensor guard({static_cast<int>(want.size()) + 64});
    guard.fill(12345.f);
    ks.bias_act(flat.data(), cc.O, g.cstride, g.W, g.OH, g.OW, b.data(), cc.relu, guard.data());
    for (size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(guard[i], want[i], tol) << "index " << i;
    for (size_t i = want.size(); i < guard.size(); ++i)
      ASSERT_EQ(guard[i], 12345.f) << "wrote past the end";
  }
}

TEST_P(SimdKernels, ConvMatchesReferenceAtNetworkShapes) {
  std::mt19937 rng(test::test_seed());
  SCOPED_TRACE(testing::Message() << "seed " << test::test_seed() << " (DOME_TEST_SEED)");
  for (int C : {15, 12, 3, 4}) check_conv(*ks, {C, 60, 60, 20, 5, false, true}, rng);
  check_conv(*ks, {20, 28, 28, 50, 5, true, true}, rng);
  check_conv(*ks, {20, 28, 28, 50, 5, false, true}, rng);
}

TEST_P(SimdKernels, ConvMatchesReferenceOnRandomOddShapes) {
  const uint32_t seed = test::test_seed() + 1;
  SCOPED_TRACE(testing::Message() << "seed " << seed << " (DOME_TEST_SEED + 1)");
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> c(1, 9), o(1, 23), hw(5, 41), kpick(0, 1), flag(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int K = kpick(rng) ? 5 : 3;
    ConvCase cc{c(rng), std::max(K, hw(rng)), std::max(K, hw(rng)), o(rng),
                K,      flag(rng) == 1,       flag(rng) == 1};
    if (cc.pool && (cc.H - K + 1 < 2 || cc.W - K + 1 < 2)) cc.pool = false;
    check_conv(*ks, cc, rng);
  }
}

void check_gemm(const simd::KernelSet& ks, int M, int K, int N, bool relu, std::mt19937& rng) {
  SCOPED_TRACE(testing::Message() << "M=" << M << " K=" << K << " N=" << N << " relu=" << relu);
  const int NR = ks.gemm_nr;
  const int panels = (N + NR - 1) / NR;
  Tensor x({M, K}), w({N, K}), b({N});
  test::fill_uniform(x, rng);
  test::fill_uniform(w, rng);
  test::fill_uniform(b, rng);
  std::vector<float> packed(static_cast<size_t>(panels) * K * NR, 0.f),
      bias(static_cast<size_t>(panels) * NR, 0.f);
  for (int n = 0; n < N; ++n) {
    bias[n] = b[n];
    for (int k = 0; k < K; ++k)
      packed[(static_cast<size_t>(n / NR) * K + k) * NR + n % NR] =
          w[static_cast<size_t>(n) * K + k];
  }
  const long ldc = static_cast<long>(panels) * NR;
  Tensor got({M, static_cast<int>(ldc)});
  simd::GemmArgs g{x.data(), K, M, K, packed.data(), bias.data(), relu, got.data(), ldc};
  ks.gemm(g, 0, panels);
  Tensor want({M, N});
  ref::fully_connected(x.data(), M, K, w.data(), b.data(), N, want.data());
  if (relu) ref::relu(want.data(), static_cast<long>(want.size()));
  const float tol = reduction_tolerance(K, 1.f);
  for (int m = 0; m < M; ++m)
    for (int n = 0; n < N; ++n)
      ASSERT_NEAR(got[m * ldc + n], want[static_cast<size_t>(m) * N + n], tol)
          << "m " << m << " n " << n;
}

TEST_P(SimdKernels, GemmMatchesReferenceOnRandomShapes) {
  const uint32_t seed = test::test_seed() + 2;
  SCOPED_TRACE(testing::Message() << "seed " << seed << " (DOME_TEST_SEED + 2)");
  std::mt19937 rng(seed);
  check_gemm(*ks, 7, 7200, 500, true, rng);  // fc1 with a partial row tile
  check_gemm(*ks, 13, 500, 196, false, rng);
  check_gemm(*ks, 1, 500, 2, false, rng);
  std::uniform_int_distribution<int> m(1, 20), k(1, 600), n(1, 150);
  for (int trial = 0; trial < 30; ++trial)
    check_gemm(*ks, m(rng), k(rng), n(rng), trial % 2 == 0, rng);
}

TEST_P(SimdKernels, GemmResultDoesNotDependOnRowTiling) {
  // Row m computed alone equals row m computed inside a batch, bit for bit.
  std::mt19937 rng(test::test_seed() + 3);
  const int M = 17, K = 777, N = 70, NR = ks->gemm_nr, panels = (N + NR - 1) / NR;
  Tensor x({M, K});
  test::fill_uniform(x, rng);
  std::vector<float> packed(static_cast<size_t>(panels) * K * NR),
      bias(static_cast<size_t>(panels) * NR);
  std::uniform_real_distribution<float> d(-1, 1);
  for (auto& v : packed) v = d(rng);
  for (auto& v : bias) v = d(rng);
  const long ldc = static_cast<long>(panels) * NR;
  Tensor all({M, static_cast<int>(ldc)}), one({1, static_cast<int>(ldc)});
  ks->gemm({x.data(), K, M, K, packed.data(), bias.data(), false, all.data(), ldc}, 0, panels);
  for (int m = 0; m < M; ++m) {
    ks->gemm({x.data() + static_cast<size_t>(m) * K, K, 1, K, packed.data(), bias.data(), false,
              one.data(), ldc},
             0, panels);
    for (int n = 0; n < N; ++n) ASSERT_EQ(one[n], all[m * ldc + n]) << "row " << m << " col " << n;
  }
}

TEST_P(SimdKernels, PeakLoopCountsFlops) {
  EXPECT_DOUBLE_EQ(ks->fma_peak_loop(10), 2.0 * 16 * ks->lanes * 10);
}

INSTANTIATE_TEST_SUITE_P(AllIsas, SimdKernels, testing::Values(Isa::Avx2, Isa::Avx512),
                         [](const testing::TestParamInfo<Isa>& i) {
                           return std::string(isa_name(i.param));
                         });

}  // namespace
}  // namespace dome
