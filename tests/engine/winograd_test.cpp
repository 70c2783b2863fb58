// The Winograd F(4x4, 5x5) convolution against the reference kernel on
// network and random shapes, and through the Network: forced Winograd vs the
// direct kernel on every built-in model, and Dome's shipped trained nets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dome/engine/error.hpp"
#include "dome/engine/kernels/reference.hpp"
#include "dome/engine/kernels/simd.hpp"
#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/shipped.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

// Error model. The kernel is a bilinear algorithm: each output is
// A^T [sum_c (G g G^T) .* (B^T d B)] A + b evaluated in fp32. Its rounding
// error is bounded (to first order) by gamma_n * S with S the same
// expression on absolute values, |A^T| [sum_c (|G||g||G^T|) .* (|B^T||d||B|)] |A|
// + |b|, and n the longest chain of roundings a term passes through: <= 4 in
// each of the two passes of the input transform, 1 for the weight transform,
// C in the product chain, <= 4 in each pass of the output transform, 1 for
// the bias: n = C + 18. The test computes S per output from the matrices of
// winograd.hpp and asserts err <= n eps S against a double reference; it
// also prints the largest err / (eps S) seen (well below 1 in practice) and
// the absolute errors.
constexpr double kEps = 1.0 / (1 << 24);  // unit roundoff of fp32

// S for every valid (unpooled) output of a case: O x OH x OW.
std::vector<double> error_scale(const Tensor& in, const Tensor& w, const Tensor& b,
                                const simd::WinoGeom& g) {
  using namespace simd;
  const int C = g.C, O = g.O;
  std::vector<double> gabs(static_cast<size_t>(O) * C * kWinoXi);
  for (int o = 0; o < O; ++o)
    for (int c = 0; c < C; ++c)
      for (int i = 0; i < kWinoA; ++i)
        for (int j = 0; j < kWinoA; ++j) {
          double s = 0;
          for (int ky = 0; ky < 5; ++ky)
            for (int kx = 0; kx < 5; ++kx)
              s += std::fabs(kWinoG[i][ky]) * std::fabs(w[((o * C + c) * 5 + ky) * 5 + kx]) *
                   std::fabs(kWinoG[j][kx]);
          gabs[(static_cast<size_t>(o) * C + c) * kWinoXi + i * kWinoA + j] = s;
        }
  std::vector<double> out(static_cast<size_t>(O) * g.OH * g.OW);
  std::vector<double> dabs(static_cast<size_t>(C) * kWinoXi);
  for (int ty = 0; ty < g.TY; ++ty)
    for (int tx = 0; tx < g.TX; ++tx) {
      for (int c = 0; c < C; ++c) {
        double d[kWinoA][kWinoA];
        for (int a = 0; a < kWinoA; ++a)
          for (int e = 0; e < kWinoA; ++e) {
            const int y = 4 * ty + a, x = 4 * tx + e;
            d[a][e] = y < g.H && x < g.W
                          ? std::fabs(in[(static_cast<size_t>(c) * g.H + y) * g.W + x])
                          : 0.0;
          }
        for (int i = 0; i < kWinoA; ++i)
          for (int j = 0; j < kWinoA; ++j) {
            double s = 0;
            for (int a = 0; a < kWinoA; ++a)
              for (int e = 0; e < kWinoA; ++e)
                s += std::fabs(kWinoBT[i][a]) * d[a][e] * std::fabs(kWinoBT[j][e]);
            dabs[static_cast<size_t>(c) * kWinoXi + i * kWinoA + j] = s;
          }
      }
      for (int o = 0; o < O; ++o) {
        double p[kWinoXi] = {};
        for (int c = 0; c < C; ++c)
          for (int k = 0; k < kWinoXi; ++k)
            p[k] += gabs[(static_cast<size_t>(o) * C + c) * kWinoXi + k] *
                    dabs[static_cast<size_t>(c) * kWinoXi + k];
        for (int oy = 0; oy < 4; ++oy)
          for (int ox = 0; ox < 4; ++ox) {
            const int y = 4 * ty + oy, x = 4 * tx + ox;
            if (y >= g.OH || x >= g.OW) continue;
            double s = std::fabs(b[o]);
            for (int i = 0; i < kWinoA; ++i)
              for (int j = 0; j < kWinoA; ++j)
                s += std::fabs(kWinoAT[oy][i]) * p[i * kWinoA + j] * std::fabs(kWinoAT[ox][j]);
            out[(static_cast<size_t>(o) * g.OH + y) * g.OW + x] = s;
          }
      }
    }
  return out;
}

class Winograd : public testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!cpu_supports(GetParam())) GTEST_SKIP() << "CPU lacks " << isa_name(GetParam());
    ks = simd::kernel_set(GetParam());
  }
  const simd::KernelSet* ks = nullptr;
};

struct Case {
  int C, H, W, O;
  bool relu, pool;
};

struct Errors {
  double eps_units = 0;   // max |got - want| / (u * S)
  double abs = 0;         // max |got - want|
  double max_out = 0;     // max |want|
  double direct_abs = 0;  // max |fp32 reference kernel - want|, for comparison
  void merge(const Errors& o) {
    eps_units = std::max(eps_units, o.eps_units);
    abs = std::max(abs, o.abs);
    direct_abs = std::max(direct_abs, o.direct_abs);
    max_out = std::max(max_out, o.max_out);
  }
};

// Checks one case against a double-precision reference (asserts the bound).
void check_winograd(const simd::KernelSet& ks, const Case& cc, std::mt19937& rng, Errors& all) {
  SCOPED_TRACE(testing::Message() << "C=" << cc.C << " H=" << cc.H << " W=" << cc.W << " O=" << cc.O
                                  << " relu=" << cc.relu << " pool=" << cc.pool);
  Tensor in({cc.C, cc.H, cc.W}), w({cc.O, cc.C, 5, 5}), b({cc.O});
  test::fill_uniform(in, rng);
  test::fill_uniform(w, rng);
  test::fill_uniform(b, rng);
  const simd::WinoGeom g = simd::wino_geom(cc.C, cc.H, cc.W, cc.O, ks.gemm_nr, cc.pool, cc.relu);
  std::vector<float> packed(static_cast<size_t>(simd::kWinoXi) * g.panels * cc.C * ks.gemm_nr);
  simd::wino_pack(w.data(), g, packed.data());
  Tensor scratch({static_cast<int>(simd::wino_scratch_floats(g))});
  scratch.fill(NAN);  // the kernel must not depend on what the scratch held
  const size_t out_size = static_cast<size_t>(cc.O) * g.out_h * g.out_w;
  Tensor got({static_cast<int>(out_size) + 64});
  got.fill(12345.f);
  ks.conv_winograd(in.data(), g, packed.data(), b.data(), scratch.data(), got.data());

  // Reference in double, and the error scale S (pooled: the max of the
  // window's scales). ReLU then pool, as the network.
  const int OH = g.OH, OW = g.OW;
  std::vector<double> want(static_cast<size_t>(cc.O) * OH * OW);
  const std::vector<double> scale = error_scale(in, w, b, g);
  for (int o = 0; o < cc.O; ++o)
    for (int y = 0; y < OH; ++y)
      for (int x = 0; x < OW; ++x) {
        double s = b[o];
        for (int c = 0; c < cc.C; ++c)
          for (int ky = 0; ky < 5; ++ky)
            for (int kx = 0; kx < 5; ++kx) {
              const double p = static_cast<double>(w[((o * cc.C + c) * 5 + ky) * 5 + kx]) *
                               in[(static_cast<size_t>(c) * cc.H + y + ky) * cc.W + x + kx];
              s += p;
            }
        const size_t i = (static_cast<size_t>(o) * OH + y) * OW + x;
        want[i] = cc.relu ? std::max(s, 0.0) : s;
      }
  auto at = [&](const std::vector<double>& v, int o, int y, int x) {
    if (!cc.pool) return v[(static_cast<size_t>(o) * OH + y) * OW + x];
    const size_t r0 = (static_cast<size_t>(o) * OH + 2 * y) * OW + 2 * x, r1 = r0 + OW;
    return std::max(std::max(v[r0], v[r0 + 1]), std::max(v[r1], v[r1 + 1]));
  };
  // The fp32 direct sum (reference kernel) for comparison.
  Tensor direct({cc.O, OH, OW}), direct_out({cc.O, g.out_h, g.out_w});
  ref::conv2d(in.data(), cc.C, cc.H, cc.W, w.data(), b.data(), cc.O, 5, 1, 0, direct.data());
  if (cc.relu) ref::relu(direct.data(), static_cast<long>(direct.size()));
  if (cc.pool)
    ref::maxpool(direct.data(), cc.O, OH, OW, 2, 2, direct_out.data());
  else
    direct_out = direct;
  Errors e;
  for (int o = 0; o < cc.O; ++o)
    for (int y = 0; y < g.out_h; ++y)
      for (int x = 0; x < g.out_w; ++x) {
        const size_t i = (static_cast<size_t>(o) * g.out_h + y) * g.out_w + x;
        const double ref = at(want, o, y, x), unit = kEps * at(scale, o, y, x);
        const double err = std::fabs(got[i] - ref);
        e.eps_units = std::max(e.eps_units, err / unit);
        e.abs = std::max(e.abs, err);
        e.max_out = std::max(e.max_out, std::fabs(ref));
        e.direct_abs = std::max(e.direct_abs, std::fabs(direct_out[i] - ref));
        ASSERT_LE(err, (cc.C + 18) * unit)
            << "o " << o << " y " << y << " x " << x << " got " << got[i] << " want " << ref;
      }
  for (size_t i = out_size; i < got.size(); ++i)
    ASSERT_EQ(got[i], 12345.f) << "wrote past the end at " << i;
  all.merge(e);
}

void print_errors(const char* what, Isa isa, const Errors& e) {
  std::printf(
      "[ winograd ] %s %s: max error %.3f u * S, max abs %.3g (direct fp32: %.3g; max |out| "
      "%.3g)\n",
      isa_name(isa), what, e.eps_units, e.abs, e.direct_abs, e.max_out);
}

TEST_P(Winograd, MatchesReferenceAtNetworkShapes) {
  std::mt19937 rng(test::test_seed());
  SCOPED_TRACE(testing::Message() << "seed " << test::test_seed() << " (DOME_TEST_SEED)");
  // conv2 of every built-in model; conv1 of LeNet-15 / LeNet-12.
  for (bool relu : {false, true}) {
    Errors e;
    check_winograd(*ks, {20, 28, 28, 50, relu, true}, rng, e);
    check_winograd(*ks, {20, 28, 28, 50, relu, false}, rng, e);
    print_errors(relu ? "conv2 20->50 28x28, relu" : "conv2 20->50 28x28", GetParam(), e);
  }
  Errors e;
  check_winograd(*ks, {15, 60, 60, 20, false, true}, rng, e);
  check_winograd(*ks, {12, 60, 60, 20, true, true}, rng, e);
  print_errors("conv1 15/12->20 60x60", GetParam(), e);
}

TEST_P(Winograd, MatchesReferenceOnRandomShapes) {
  const uint32_t seed = test::test_seed() + 2;
  SCOPED_TRACE(testing::Message() << "seed " << seed << " (DOME_TEST_SEED + 2)");
  std::mt19937 rng(seed);
  // Sizes that are not whole tiles, channel counts on both sides of the
  // vector width and the gemm panel, 1-channel and 1-output cases.
  std::uniform_int_distribution<int> c(1, 40), o(1, 80), hw(5, 37), flag(0, 1);
  Errors e;
  for (int trial = 0; trial < 40; ++trial) {
    Case cc{c(rng), hw(rng), hw(rng), o(rng), flag(rng) == 1, flag(rng) == 1};
    if (cc.H - 4 < 2 || cc.W - 4 < 2) cc.pool = false;
    check_winograd(*ks, cc, rng, e);
    if (HasFatalFailure()) return;
  }
  print_errors("random shapes", GetParam(), e);
}

INSTANTIATE_TEST_SUITE_P(Isas, Winograd, testing::Values(Isa::Avx2, Isa::Avx512),
                         [](const testing::TestParamInfo<Isa>& i) { return isa_name(i.param); });

Tensor random_images(const ModelDesc& m, int batch, uint32_t seed) {
  Tensor t({batch, m.input[0], m.input[1], m.input[2]});
  std::mt19937 rng(seed);
  test::fill_uniform(t, rng, 0.f, 1.f);
  return t;
}

// Largest |a - b| / (1 + |b|) over two outputs.
double max_rel_diff(const Tensor& a, const Tensor& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::fabs(a[i] - b[i]) / (1.0 + std::fabs(b[i])));
  return worst;
}

TEST(WinogradNetwork, AutoPicksWinogradForConv2OnlyAndDirectWhenAsked) {
  const ModelDesc m = models::by_name("lenet-15");
  const WeightFile w = random_weights(m, 3);
  for (Isa isa : {Isa::Avx2, Isa::Avx512}) {
    if (!cpu_supports(isa)) continue;
    EXPECT_TRUE(Network(m, w.tensors, {1, isa, false, ConvAlgo::Auto}).winograd());
    EXPECT_TRUE(Network(m, w.tensors, {1, isa, false, ConvAlgo::Winograd}).winograd());
    EXPECT_FALSE(Network(m, w.tensors, {1, isa, false, ConvAlgo::Direct}).winograd());
  }
  // The scalar path is the reference, whatever is asked.
  EXPECT_FALSE(Network(m, w.tensors, {1, Isa::Scalar, false, ConvAlgo::Winograd}).winograd());
}

TEST(WinogradNetwork, MatchesDirectOnEveryModel) {
  for (const std::string& name : models::builtin_model_names()) {
    SCOPED_TRACE(name);
    const ModelDesc m = models::by_name(name);
    const WeightFile w = random_weights(m, 11);
    const Tensor in = random_images(m, 7, test::test_seed() + 3);
    for (Isa isa : {Isa::Avx2, Isa::Avx512}) {
      if (!cpu_supports(isa)) continue;
      SCOPED_TRACE(isa_name(isa));
      Network direct(m, w.tensors, {2, isa, false, ConvAlgo::Direct});
      Network wino(m, w.tensors, {2, isa, false, ConvAlgo::Winograd});  // conv1 too
      Tensor a, b;
      direct.run(in, a);
      wino.run(in, b);
      ASSERT_EQ(a.shape(), b.shape());
      // The same bound as the SIMD paths against the reference.
      EXPECT_LT(max_rel_diff(b, a), 2e-4);
    }
  }
}

TEST(WinogradNetwork, ShippedTrainedNetsMatchDirect) {
  for (const std::string name : {"lenet-4-relu", "psn-196-relu", "lenet-15-relu"}) {
    SCOPED_TRACE(name);
    const WeightFile w = WeightFile::read(shipped_weights_file(name));
    const Tensor in = random_images(w.model, 16, test::test_seed() + 4);
    for (Isa isa : {Isa::Avx2, Isa::Avx512}) {
      if (!cpu_supports(isa)) continue;
      SCOPED_TRACE(isa_name(isa));
      Network direct(w.model, w.tensors, {1, isa, false, ConvAlgo::Direct});
      Network wino(w.model, w.tensors, {2, isa, false, ConvAlgo::Auto});
      ASSERT_TRUE(wino.winograd());
      Tensor a, b;
      direct.run(in, a);
      wino.run(in, b);
      const double d = max_rel_diff(b, a);
      std::printf("[ winograd ] %s %s: max |winograd - direct| / (1 + |direct|) = %.2e\n",
                  name.c_str(), isa_name(isa), d);
      EXPECT_LT(d, 1e-4);
    }
  }
}

TEST(WinogradNetwork, ConvAlgoNames) {
  for (ConvAlgo a : {ConvAlgo::Auto, ConvAlgo::Direct, ConvAlgo::Winograd})
    EXPECT_EQ(conv_algo_from_name(conv_algo_name(a)), a);
  EXPECT_THROW(conv_algo_from_name("fft"), Error);
}

}  // namespace
}  // namespace dome
