// The network descriptions (SPEC section 5) and the orientation table
// (SPEC section 6).
#include "dome/models/models.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "dome/engine/error.hpp"
#include "dome/models/orientations.hpp"

namespace dome {
namespace {

TEST(Models, CostsMatchTheSpec) {
  // SPEC: LeNet-15 41.5 M MACs, LeNet-12 36.8, LeNet-3 22.7, LeNet-4 24.3, PSN-196 22.8.
  EXPECT_NEAR(models::lenet(15, false).macs_per_image() / 1e6, 41.5, 0.1);
  EXPECT_NEAR(models::lenet(12, false).macs_per_image() / 1e6, 36.8, 0.1);
  EXPECT_NEAR(models::lenet(3, false).macs_per_image() / 1e6, 22.7, 0.1);
  EXPECT_NEAR(models::lenet(4, true).macs_per_image() / 1e6, 24.3, 0.1);
  EXPECT_NEAR(models::psn196(false).macs_per_image() / 1e6, 22.8, 0.1);
}

TEST(Models, ShapesAndVariants) {
  const ModelDesc caffe = models::lenet(15, false), torch = models::lenet(15, true);
  EXPECT_EQ(caffe.output_shape(), (Shape{2}));
  EXPECT_EQ(torch.layers.size(), caffe.layers.size() + 2);
  EXPECT_EQ(torch.layers[1].type, LayerType::ReLU);
  EXPECT_NE(caffe.layers[1].type, LayerType::ReLU);
  EXPECT_EQ(caffe.layer_output_shapes()[2], (Shape{50, 24, 24}));  // conv2
  EXPECT_EQ(models::psn196(false).output_shape(), (Shape{196}));
  EXPECT_EQ(models::psn196(false).layers.back().type, LayerType::Sigmoid);
  EXPECT_THROW(models::lenet(5, false), Error);
  EXPECT_THROW(models::by_name("lenet-16"), Error);
  for (const auto& n : models::builtin_model_names()) EXPECT_EQ(models::by_name(n).name, n);
}

TEST(Models, JsonRoundTripAndValidation) {
  const ModelDesc m = models::psn196(true);
  EXPECT_EQ(ModelDesc::from_json(m.to_json()), m);
  auto j = m.to_json();
  j["layers"][0]["type"] = "deconv";
  EXPECT_THROW(ModelDesc::from_json(j), Error);
  j = m.to_json();
  j["layers"][0]["in"] = 4;  // 3-channel input
  EXPECT_THROW(ModelDesc::from_json(j), Error);
}

TEST(Orientations, FramesAreOrthonormalRightHandedAndPointIntoTheScene) {
  const auto& table = models::quarter_dome_orientations();
  ASSERT_EQ(table.size(), 196u);
  for (size_t i = 0; i < table.size(); ++i) {
    const Eigen::Matrix3f& R = table[i];
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff(), 1e-5f) << i;
    EXPECT_NEAR(R.determinant(), 1.f, 1e-5f) << i;
    EXPECT_GT(R(2, 0), 0.f) << "approach " << i << " must point away from the camera (+z)";
  }
}

TEST(Orientations, FourRotationsShareTheApproachAndStep45Degrees) {
  const auto& table = models::quarter_dome_orientations();
  for (int d = 0; d < models::kDomeDirections; ++d)
    for (int r = 1; r < models::kDomeRotations; ++r) {
      const Eigen::Matrix3f &a = table[4 * d], &b = table[4 * d + r];
      EXPECT_LT((a.col(0) - b.col(0)).norm(), 1e-6f);
      EXPECT_NEAR(std::acos(std::clamp(a.col(1).dot(b.col(1)), -1.f, 1.f)) * 180 / M_PI, 45.0 * r,
                  1e-3);
    }
}

TEST(Orientations, DirectionsCoverTheHalfDomeNearUniformly) {
  const auto& table = models::quarter_dome_orientations();
  std::vector<Eigen::Vector3f> dirs;
  for (int d = 0; d < models::kDomeDirections; ++d) dirs.push_back(table[4 * d].col(0));
  // Separation: no two directions closer than 14 degrees.
  double min_sep = 180;
  for (size_t a = 0; a < dirs.size(); ++a)
    for (size_t b = a + 1; b < dirs.size(); ++b)
      min_sep =
          std::min(min_sep, std::acos(std::clamp(dirs[a].dot(dirs[b]), -1.f, 1.f)) * 180 / M_PI);
  EXPECT_GT(min_sep, 14.0);
  // Coverage: every direction of the half dome lies within 20 degrees of one
  // of the 49 (measured: 19.2, worst at the rim; an ideal 49-cap cover needs
  // about 11.6, so this is within a factor 1.7 of the best possible).
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3f v(g(rng), g(rng), std::fabs(g(rng)));
    v.normalize();
    double best = 180;
    for (const auto& d : dirs)
      best = std::min(best, std::acos(std::clamp(v.dot(d), -1.f, 1.f)) * 180 / M_PI);
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 20.0);
  // Balance: the 24 directions nearest the viewing axis hold about half the area.
  int upper = 0;
  for (const auto& d : dirs) upper += d.z() > 0.5f;
  EXPECT_NEAR(upper, 24.5, 2);
}

TEST(Orientations, TableIsDeterministicAndFlattenedRowMajor) {
  const auto flat = models::quarter_dome_table_flat();
  ASSERT_EQ(flat.size(), 196u * 9);
  const auto& table = models::quarter_dome_orientations();
  EXPECT_EQ(flat[9 * 5 + 3 * 1 + 2], table[5](1, 2));
  EXPECT_EQ(flat, models::quarter_dome_table_flat());
}

}  // namespace
}  // namespace dome
