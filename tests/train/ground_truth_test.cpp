// Ground-truth labels against true meshes: poses whose answer is known by
// construction (a box and a sphere grasped across, fingers too close, the
// palm inside, below a table), overlapping components, determinism.
#include "dome/train/ground_truth.hpp"

#include <gtest/gtest.h>

#include "dome/engine/error.hpp"

namespace dome::train {
namespace {

sim::MeshObject single(sim::TriangleMesh m) {
  sim::MeshObject o;
  o.family = "test";
  o.components.push_back(std::move(m));
  return o;
}

// A top-down hand over the point (0, 0, z_top): approach -z, closing along x.
HandFrame top_down(double z_top, double tips_below, double center = 0) {
  HandFrame f;
  f.sample = Eigen::Vector3d(0, 0, z_top);
  f.rotation.col(0) = Eigen::Vector3d(0, 0, -1);
  f.rotation.col(1) = Eigen::Vector3d(1, 0, 0);
  f.rotation.col(2) = f.rotation.col(0).cross(f.rotation.col(1));
  f.top = tips_below;
  f.bottom = tips_below - HandGeometry{}.hand_depth;
  f.center = center;
  return f;
}

TEST(GroundTruth, BoxGraspedAcrossIsPositive) {
  const GroundTruth gt(single(sim::make_box({0.04, 0.04, 0.08})), std::nullopt, {}, {}, 1);
  EXPECT_GT(gt.surface().size(), 5000u);
  GraspLabel l;
  EXPECT_TRUE(gt.passes(top_down(0.04, 0.03), &l));
  EXPECT_FALSE(l.collision);
  const GraspLabel robust = gt.label(top_down(0.04, 0.03), 7);
  EXPECT_TRUE(robust.positive);
  EXPECT_GE(robust.votes, 3);
  // Deterministic for a seed.
  EXPECT_EQ(gt.label(top_down(0.04, 0.03), 7).votes, robust.votes);
}

TEST(GroundTruth, CollisionsAreNegative) {
  // Wider than the 10 cm aperture: the fingers land on the box.
  const GroundTruth wide(single(sim::make_box({0.11, 0.04, 0.08})), std::nullopt, {}, {}, 1);
  GraspLabel l;
  EXPECT_FALSE(wide.passes(top_down(0.04, 0.03), &l));
  EXPECT_TRUE(l.collision);
  // Pushed 1 cm too deep: the palm enters the box.
  const GroundTruth box(single(sim::make_box({0.04, 0.04, 0.08})), std::nullopt, {}, {}, 1);
  EXPECT_FALSE(box.passes(top_down(0.04, 0.07), &l));
  EXPECT_TRUE(l.collision);
  // Entirely inside a big box (no surface point in the fingers): still a collision.
  const GroundTruth big(single(sim::make_box({0.3, 0.3, 0.3})), std::nullopt, {}, {}, 1);
  EXPECT_FALSE(big.passes(top_down(0.0, 0.03), &l));
  EXPECT_TRUE(l.collision);
  // A table right under the box's top: the fingertips would go through it.
  const GroundTruth table(single(sim::make_box({0.04, 0.04, 0.08})), 0.02, {}, {}, 1);
  EXPECT_FALSE(table.passes(top_down(0.04, 0.03), &l));
  EXPECT_TRUE(l.collision);
}

TEST(GroundTruth, FrictionConeDecidesOnASphere) {
  const GroundTruth gt(single(sim::make_sphere(0.02, 48, 96)), std::nullopt, {}, {}, 3);
  GraspLabel l;
  // Across the centre: contacts with normals along the closing direction.
  EXPECT_TRUE(gt.passes(top_down(0.02, 0.02), &l));
  // Only the cap's top 2 mm between the fingers, whose normals point up,
  // outside the 20 degree cone about the closing direction.
  EXPECT_FALSE(gt.passes(top_down(0.02, 0.002), &l));
  EXPECT_FALSE(l.collision);
  EXPECT_FALSE(l.antipodal);
  // Nothing between the fingers: not antipodal.
  EXPECT_FALSE(gt.passes(top_down(0.1, 0.02), &l));
}

TEST(GroundTruth, OverlappingComponentsKeepOnlyTheOuterSurface) {
  sim::MeshObject o;
  o.components = {sim::make_sphere(0.02), sim::make_sphere(0.02)};
  o.components[1].transform(Eigen::Isometry3d(Eigen::Translation3d(0.02, 0, 0)));
  const GroundTruth gt(o, std::nullopt, {}, {}, 1);
  const Eigen::Vector3f c0(0, 0, 0), c1(0.02f, 0, 0);
  size_t buried = 0;
  for (const auto& p : gt.surface().points)
    if ((p - c0).norm() < 0.0195f || (p - c1).norm() < 0.0195f) ++buried;
  EXPECT_EQ(buried, 0u);
  EXPECT_TRUE(gt.inside({0.01, 0, 0}));
  EXPECT_FALSE(gt.inside({0.05, 0, 0}));
}

TEST(GroundTruth, RejectsBadParameters) {
  GroundTruthParams p;
  p.point_spacing = 0;
  EXPECT_THROW(GroundTruth(single(sim::make_sphere(0.02)), std::nullopt, {}, p, 1), Error);
  EXPECT_THROW(GroundTruth(sim::MeshObject{}, std::nullopt, {}, {}, 1), Error);
}

}  // namespace
}  // namespace dome::train
