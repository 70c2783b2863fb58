// The network runtime: every model on every ISA against the plain reference
// path, identical results for every thread count and batch split, no heap
// allocation after the first call, clear errors for wrong shapes.
#include "dome/engine/network.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

// Counts heap allocations in this test binary (for the no-allocation test).
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace dome {
namespace {

Tensor random_batch(const ModelDesc& m, int batch, uint32_t seed) {
  Tensor t({batch, m.input[0], m.input[1], m.input[2]});
  std::mt19937 rng(seed);
  test::fill_uniform(t, rng, 0.f, 1.f);
  return t;
}

class AllModels : public testing::TestWithParam<std::string> {};

TEST_P(AllModels, SimdPathsMatchReferencePath) {
  const ModelDesc m = models::by_name(GetParam());
  const WeightFile w = random_weights(m, 7);
  const Tensor in = random_batch(m, 5, test::test_seed());
  Tensor want, got;
  Network reference(m, w.tensors, {1, Isa::Scalar});
  reference.run(in, want);
  for (Isa isa : {Isa::Avx2, Isa::Avx512}) {
    if (!cpu_supports(isa)) continue;
    SCOPED_TRACE(isa_name(isa));
    Network net(m, w.tensors, {2, isa});
    net.run(in, got);
    ASSERT_EQ(got.shape(), want.shape());
    // Logits of order 1 after reductions of 375..7200 terms.
    for (size_t i = 0; i < want.size(); ++i)
      ASSERT_NEAR(got[i], want[i], 2e-4f * (1 + std::fabs(want[i]))) << i;
  }
}

TEST_P(AllModels, ResultsIdenticalForEveryThreadCountAndBatchSplit) {
  const ModelDesc m = models::by_name(GetParam());
  const WeightFile w = random_weights(m, 8);
  const int batch = 13;
  const Tensor in = random_batch(m, batch, test::test_seed() + 1);
  Network one(m, w.tensors, {1, active_isa()});
  Tensor whole;
  one.run(in, whole);
  for (int threads : {2, 3}) {
    Network net(m, w.tensors, {threads, active_isa()});
    Tensor out;
    net.run(in, out);
    for (size_t i = 0; i < whole.size(); ++i)
      ASSERT_EQ(out[i], whole[i]) << threads << " threads, index " << i;
  }
  // Each image alone, and the batch split 6 + 7, give the same bits.
  const size_t per_image = in.item_size();
  for (int split : {1, 6}) {
    for (int start = 0; start < batch; start += split) {
      const int n = std::min(split, batch - start);
      Tensor part({n, m.input[0], m.input[1], m.input[2]}), out;
      std::copy(in.item(start), in.item(start) + n * per_image, part.data());
      one.run(part, out);
      for (int k = 0; k < n; ++k)
        for (int o = 0; o < m.output_size(); ++o)
          ASSERT_EQ(out.item(k)[o], whole.item(start + k)[o])
              << "split " << split << " image " << start + k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, AllModels, testing::ValuesIn(models::builtin_model_names()),
                         [](const testing::TestParamInfo<std::string>& i) {
                           std::string s = i.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

TEST(Network, NoHeapAllocationAfterFirstCallOfABatchSize) {
  const ModelDesc m = models::lenet(15, false);
  const WeightFile w = random_weights(m, 9);
  Network net(m, w.tensors, {2, active_isa()});
  const Tensor big = random_batch(m, 8, 1), small = random_batch(m, 3, 2);
  Tensor out;
  net.run(big, out);
  const long before = g_allocations.load();
  net.run(big, out);
  net.run(small, out);  // smaller batches reuse the workspace
  net.run(big, out);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Network, WrongInputShapeNamesBothShapes) {
  const ModelDesc m = models::lenet(15, false);
  Network net(m, random_weights(m, 1).tensors, {1, active_isa()});
  Tensor in({2, 12, 60, 60}), out;
  try {
    net.run(in, out);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("[2, 12, 60, 60]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("15, 60, 60"), std::string::npos) << e.what();
  }
}

TEST(Network, MissingOrMisshapenWeightsAreRefused) {
  const ModelDesc m = models::lenet(3, false);
  auto tensors = random_weights(m, 1).tensors;
  tensors.erase("fc1.bias");
  EXPECT_THROW(Network(m, tensors, {1, Isa::Scalar}), Error);
  auto t2 = random_weights(m, 1).tensors;
  t2["conv1.weight"] = Tensor({20, 4, 5, 5});
  EXPECT_THROW(Network(m, t2, {1, Isa::Scalar}), Error);
}

TEST(Network, GeneralConvolutionsUseTheReferencePath) {
  // Stride 2 and padding take the reference kernel even on SIMD ISAs.
  ModelDesc m;
  m.name = "custom";
  m.input = {3, 17, 19};
  LayerDesc c;
  c.type = LayerType::Conv;
  c.name = "c";
  c.in = 3;
  c.out = 7;
  c.kernel = 3;
  c.stride = 2;
  c.pad = 1;
  LayerDesc f;
  f.type = LayerType::FullyConnected;
  f.name = "f";
  f.in = 7 * 9 * 10;
  f.out = 5;
  LayerDesc s;
  s.type = LayerType::Softmax;
  s.name = "s";
  m.layers = {c, f, s};
  const WeightFile w = random_weights(m, 3);
  const Tensor in = random_batch(m, 4, 5);
  Tensor a, b;
  Network(m, w.tensors, {1, Isa::Scalar}).run(in, a);
  Network(m, w.tensors, {2, active_isa()}).run(in, b);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-5f);
  for (int n = 0; n < 4; ++n) {
    float sum = 0;
    for (int o = 0; o < 5; ++o) sum += b.item(n)[o];
    EXPECT_NEAR(sum, 1.f, 1e-5f);
  }
}

}  // namespace
}  // namespace dome
