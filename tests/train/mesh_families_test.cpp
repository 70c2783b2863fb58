// Procedural object families: closed and outward-facing, sizes that follow
// the gripper, reproducible by seed.
#include "dome/sim/mesh_families.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "dome/engine/error.hpp"
#include "dome/sim/depth_camera.hpp"

namespace dome::sim {
namespace {

TEST(MeshFamilies, SizeRangeFollowsTheHand) {
  const SizeRange gpd = SizeRange::for_hand(HandGeometry{});  // aperture 0.10, capped at 0.085
  EXPECT_NEAR(gpd.min_extent, 0.01, 1e-12);
  EXPECT_NEAR(gpd.max_extent, 0.07, 1e-12);
  HandGeometry small;
  small.hand_outer_diameter = 0.07;  // 5 cm aperture
  const SizeRange s = SizeRange::for_hand(small);
  EXPECT_NEAR(s.max_extent, 0.05 * 7 / 8.5, 1e-12);
  EXPECT_THROW(check_family("teapot"), Error);
}

TEST(MeshFamilies, PrimitivesAreClosedAndOutward) {
  std::string why;
  for (const TriangleMesh& m :
       {make_torus(0.03, 0.01), make_arc_tube(0.03, 0.005, -2.0, 2.0),
        make_lathe({{0, 0}, {0.02, 0}, {0.02, 0.05}, {0.017, 0.05}, {0.017, 0.003}, {0, 0.003}},
                   16)}) {
    EXPECT_TRUE(is_closed_oriented(m, &why)) << why;
    EXPECT_GT(signed_volume(m), 0);
  }
  // A torus' volume is 2 pi^2 R r^2 (the polygonal one a little less).
  const double v = signed_volume(make_torus(0.03, 0.01, 64, 32));
  EXPECT_NEAR(v, 2 * M_PI * M_PI * 0.03 * 0.01 * 0.01, 0.02 * v);
  EXPECT_THROW(make_lathe({{0, 0}, {0.01, 0}}, 8), Error);
  EXPECT_THROW(make_torus(0.01, 0.02), Error);
}

// Rays from outside toward the object meet a triangle whose normal faces the
// ray: the normals point outward (an independent check of the winding).
void expect_outward(const TriangleMesh& mesh, const std::string& what) {
  RayCaster caster(mesh);
  // Aimed at triangle centroids (a ray at a torus' centre would pass
  // through its hole; one at a vertex may graze an edge).
  int hits = 0;
  for (int i = 0; i < 20; ++i) {
    const double z = 1 - (i + 0.5) / 10.0, phi = i * 2.399963;
    const Eigen::Vector3d dir(std::sqrt(1 - z * z) * std::cos(phi),
                              std::sqrt(1 - z * z) * std::sin(phi), z);
    const auto& t = mesh.triangles[(static_cast<size_t>(i) * 7919) % mesh.triangles.size()];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.vertices[static_cast<size_t>(t[k])].cast<double>() / 3;
    int tri = -1;
    caster.cast(c - 0.5 * dir, dir, &tri);
    if (tri < 0) continue;
    ++hits;
    EXPECT_LT(mesh.face_normal(static_cast<size_t>(tri)).cast<double>().dot(dir), 0) << what;
  }
  EXPECT_GE(hits, 19) << what;
}

TEST(MeshFamilies, EveryFamilyIsClosedOutwardAndSized) {
  const SizeRange range;  // 1-7 cm
  for (const std::string& family : object_families()) {
    for (uint64_t seed : {1u, 2u, 3u, 17u}) {
      const MeshObject o = make_object(family, seed, range);
      const std::string what = family + " seed " + std::to_string(seed);
      ASSERT_FALSE(o.components.empty()) << what;
      for (const auto& c : o.components) {
        std::string why;
        EXPECT_TRUE(is_closed_oriented(c, &why)) << what << ": " << why;
        EXPECT_GT(signed_volume(c), 0) << what;
      }
      expect_outward(o.combined(), what);
      const Eigen::Vector3f size = o.bounds().sizes();
      // Something to grasp fits the gripper; nothing is tiny or huge.
      EXPECT_LE(size.minCoeff(), (family == "union" ? 2.0 : 1.0) * range.max_extent + 1e-6) << what;
      EXPECT_GE(size.minCoeff(), 0.5 * range.min_extent) << what;
      EXPECT_LE(size.maxCoeff(), 3.5 * range.max_extent) << what;
      EXPECT_LT(o.bounds().center().norm(), 1e-4) << what;
    }
  }
}

TEST(MeshFamilies, DeterministicBySeed) {
  const SizeRange range;
  for (const std::string& family : object_families()) {
    const TriangleMesh a = make_object(family, 5, range).combined();
    const TriangleMesh b = make_object(family, 5, range).combined();
    const TriangleMesh c = make_object(family, 6, range).combined();
    ASSERT_EQ(a.vertices.size(), b.vertices.size()) << family;
    for (size_t i = 0; i < a.vertices.size(); ++i)
      ASSERT_EQ(a.vertices[i], b.vertices[i]) << family;
    const bool same = a.vertices.size() == c.vertices.size() &&
                      std::equal(a.vertices.begin(), a.vertices.end(), c.vertices.begin());
    EXPECT_FALSE(same) << family << ": seeds 5 and 6 gave the same object";
  }
}

}  // namespace
}  // namespace dome::sim
