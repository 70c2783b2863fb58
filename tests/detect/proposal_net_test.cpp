// The proposal net's shared-conv1 path (conv1 once per whole height map,
// windows summed per sample) against the plain per-crop network, on a random
// cloud with samples inside, at the edge of and outside the maps' cube.
#include "dome/detect/proposal_net.hpp"

#include <random>

#include "dome/detect/window_sum.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/isa.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

// Points on a few tilted planes and a sphere around (0, 0, 0.5), camera frame.
Eigen::Matrix3Xf random_cloud(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  Eigen::Matrix3Xf p(3, n);
  for (int i = 0; i < n; ++i) {
    const float a = u(rng) * 0.18f, b = u(rng) * 0.18f;
    switch (i % 3) {
      case 0:
        p.col(i) = Eigen::Vector3f(a, b, 0.55f + 0.2f * a - 0.1f * b);
        break;
      case 1:
        p.col(i) = Eigen::Vector3f(a, 0.05f + 0.3f * a, 0.5f + b);
        break;
      default: {
        const Eigen::Vector3f d = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
        p.col(i) = Eigen::Vector3f(0.03f, -0.02f, 0.48f) + 0.06f * d;
      }
    }
  }
  return p;
}

// The model without its final sigmoid, so that the comparison sees logits
// rather than saturated probabilities.
ModelDesc without_sigmoid(ModelDesc m) {
  if (!m.layers.empty() && m.layers.back().type == LayerType::Sigmoid) m.layers.pop_back();
  return m;
}

// A small model without pooling after conv1 (the other gather branch).
ModelDesc small_no_pool() {
  ModelDesc m;
  m.name = "small-no-pool";
  m.input = {3, 20, 20};
  LayerDesc c1;
  c1.type = LayerType::Conv;
  c1.name = "conv1";
  c1.in = 3;
  c1.out = 8;
  c1.kernel = 5;
  LayerDesc r;
  r.type = LayerType::ReLU;
  r.name = "relu1";
  LayerDesc c2 = c1;
  c2.name = "conv2";
  c2.in = 8;
  c2.out = 6;
  c2.kernel = 3;
  LayerDesc fc;
  fc.type = LayerType::FullyConnected;
  fc.name = "fc1";
  fc.in = 6 * 14 * 14;
  fc.out = 10;
  m.layers = {c1, r, c2, fc};
  return m;
}

struct Case {
  ModelDesc model;
  ProposalEncoderParams params;
  std::vector<Eigen::Vector3d> samples;
  Eigen::Matrix3Xf cloud;
};

Case make_case(const ModelDesc& model, uint32_t seed) {
  std::mt19937 rng(seed);
  Case c;
  c.model = model;
  c.cloud = random_cloud(rng, 20000);
  c.params.point_of_interest = Eigen::Vector3d(0.01, -0.01, 0.52);
  c.params.crop_size = model.input[1];
  for (int i = 0; i < 150; ++i) c.samples.push_back(c.cloud.col(i * 97).cast<double>());
  // Near the cube's faces (window partly over the zero padding) and outside.
  const Eigen::Vector3d lo = c.params.point_of_interest.array() - c.params.cube_extent / 2;
  c.samples.push_back(lo + Eigen::Vector3d(1e-4, 0.2, 0.1));
  c.samples.push_back(lo + Eigen::Vector3d(0.3999, 0.3999, 0.3999));
  c.samples.push_back(lo - Eigen::Vector3d(0.01, 0, 0));
  c.samples.push_back(Eigen::Vector3d(0, 0, std::nan("")));
  return c;
}

void expect_paths_agree(const ModelDesc& model, uint32_t seed) {
  const Case c = make_case(model, seed);
  const WeightFile w = random_weights(model, seed);
  const ProposalNet net(w, 2);
  ASSERT_TRUE(net.supports_shared_conv1());
  const ThreeViewMaps maps(c.params, c.cloud);
  ThreadPool pool(2);
  Timings t;
  std::vector<float> shared, plain;
  const CropStats a =
      net.score(maps, c.samples, shared, pool, t, {}, ProposalNet::Mode::SharedConv1);
  const CropStats b = net.score(maps, c.samples, plain, pool, t, {}, ProposalNet::Mode::PerCrop);
  ASSERT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.outside, 2u);  // the one outside the cube and the NaN
  ASSERT_EQ(shared.size(), plain.size());
  ASSERT_EQ(shared.size(), c.samples.size() * static_cast<size_t>(net.outputs()));
  float scale = 0, worst = 0;
  for (size_t i = 0; i < plain.size(); ++i) scale = std::max(scale, std::fabs(plain[i]));
  ASSERT_GT(scale, 0.f);
  const size_t no = static_cast<size_t>(net.outputs());
  for (size_t i = 0; i < plain.size(); ++i) {
    if (a.flags[i / no]) continue;  // zero crop vs zero input: not compared
    worst = std::max(worst, std::fabs(shared[i] - plain[i]));
    EXPECT_NEAR(shared[i], plain[i], 1e-4f * scale) << "sample " << i / no << " output " << i % no;
  }
  // Summation order differs, so exact equality would be luck; a wrong window
  // or layout gives differences of the order of the scale.
  ::testing::Test::RecordProperty("worst_relative_difference", std::to_string(worst / scale));
  // Deterministic whatever the thread count and on repeated calls (buffers reused).
  ThreadPool one(1);
  std::vector<float> again;
  net.score(maps, c.samples, again, one, t);
  EXPECT_EQ(again, shared);
  net.score(maps, c.samples, again, pool, t);
  EXPECT_EQ(again, shared);
}

TEST(ProposalNet, SharedConv1MatchesPerCropPsn196) {
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  expect_paths_agree(without_sigmoid(models::psn196(false)), test::test_seed());
}

TEST(ProposalNet, SharedConv1MatchesPerCropPsn196Relu) {
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  expect_paths_agree(without_sigmoid(models::psn196(true)), test::test_seed() + 1);
}

TEST(ProposalNet, SharedConv1MatchesPerCropWithoutPooling) {
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  expect_paths_agree(small_no_pool(), test::test_seed() + 2);
}

TEST(ProposalNet, ProbabilitiesAgreeWithSigmoid) {
  // The real psn-196 with its sigmoid: the default path gives the reference's
  // probabilities.
  const ModelDesc model = models::psn196(false);
  const Case c = make_case(model, test::test_seed());
  const ProposalNet net(random_weights(model, 7), 2);
  const ThreeViewMaps maps(c.params, c.cloud);
  ThreadPool pool(2);
  Timings t;
  std::vector<float> shared, plain;
  net.score(maps, c.samples, shared, pool, t);
  const CropStats st = net.score(maps, c.samples, plain, pool, t, {}, ProposalNet::Mode::PerCrop);
  for (size_t i = 0; i < plain.size(); ++i)
    if (!st.flags[i / 196]) EXPECT_NEAR(shared[i], plain[i], 1e-4f) << i;
  EXPECT_GT(t.get("conv1_maps"), 0.0);
}

TEST(ProposalNet, WindowSumSimdIsBitIdenticalToPlain) {
  if (!cpu_supports(Isa::Avx512)) GTEST_SKIP() << "no AVX-512 on this CPU";
  std::mt19937 rng(test::test_seed());
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  const long ld = 70;
  std::vector<float> planes(3 * ld * 72 + 64);
  for (auto& v : planes) v = u(rng);
  for (int C : {2, 6, 20, 32, 34, 56, 64, 66})
    for (bool relu : {false, true}) {
      std::vector<float> a(static_cast<size_t>(C * C / 4) + 1, 7.f), b = a;
      const float* w0 = planes.data() + 3;
      const float* w1 = planes.data() + ld * 72 + 1;
      const float* w2 = planes.data() + 2 * ld * 72 + 5;
      window_sum_pool2_plain(w0, w1, w2, ld, C, 0.25f, relu, a.data());
      window_sum_pool2_avx512(w0, w1, w2, ld, C, 0.25f, relu, b.data());
      EXPECT_EQ(a, b) << "C " << C << " relu " << relu;  // including the untouched last element
    }
}

TEST(ProposalNet, RejectsMismatchedCropSize) {
  const ProposalNet net(random_weights(models::psn196(false), 1), 1);
  ProposalEncoderParams p;
  p.crop_size = 40;
  Eigen::Matrix3Xf cloud(3, 1);
  cloud.col(0) = Eigen::Vector3f(0, 0, 0.5f);
  const ThreeViewMaps maps(p, cloud);
  ThreadPool pool(1);
  Timings t;
  std::vector<float> out;
  EXPECT_THROW(net.score(maps, {Eigen::Vector3d(0, 0, 0.5)}, out, pool, t), Error);
}

}  // namespace
}  // namespace dome::detect
