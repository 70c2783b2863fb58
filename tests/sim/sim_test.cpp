// Synthetic meshes and the simulated depth camera.
#include <cmath>

#include "dome/engine/error.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/mesh.hpp"
#include "dome/sim/scene.hpp"
#include "test_util.hpp"

namespace dome::sim {
namespace {

// Signed volume by the divergence theorem: positive and equal to the solid's
// volume only for a closed mesh with outward winding.
double volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = m.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = m.vertices[static_cast<size_t>(t[2])].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

TEST(Mesh, PrimitivesAreClosedAndOutward) {
  EXPECT_NEAR(volume(make_box({0.1, 0.2, 0.3})), 0.006, 1e-9);
  EXPECT_NEAR(volume(make_cylinder(0.05, 0.1, 256)), M_PI * 0.05 * 0.05 * 0.1, 2e-6);
  EXPECT_NEAR(volume(make_sphere(0.05, 128, 256)), 4.0 / 3 * M_PI * 0.05 * 0.05 * 0.05, 2e-6);
  for (const auto& m : {make_box({1, 1, 1}), make_cylinder(1, 1), make_sphere(1)})
    EXPECT_NO_THROW(m.validate());
  EXPECT_THROW(make_box({0, 1, 1}), Error);
  EXPECT_THROW(make_cylinder(1, 1, 2), Error);
}

TEST(DepthCamera, HitsASphereAtTheRightDepthWithNormals) {
  TriangleMesh sphere = make_sphere(0.1, 64, 128);
  RayCaster caster(sphere);
  DepthCamera cam;
  cam.intrinsics = CameraIntrinsics::from_fov(64, 48, 40);
  cam.pose = DepthCamera::look_at({0, 0, 1.0}, {0, 0, 0}, {0, 1, 0});
  const DepthView v = caster.render(cam, 2);
  ASSERT_EQ(v.cloud.width, 64u);
  ASSERT_EQ(v.cloud.height, 48u);
  EXPECT_GT(v.valid_points(), 50u);
  EXPECT_LT(v.valid_points(), 64u * 48u);  // the sphere does not fill the view
  for (size_t i = 0; i < v.cloud.size(); ++i) {
    if (v.triangle[i] < 0) {
      EXPECT_TRUE(std::isnan(v.cloud[i].x));
      continue;
    }
    const Eigen::Vector3d p(v.cloud[i].x, v.cloud[i].y, v.cloud[i].z);
    EXPECT_NEAR(p.norm(), 0.1, 0.002);  // on the (tessellated) sphere
    const Eigen::Vector3d n(v.cloud[i].normal_x, v.cloud[i].normal_y, v.cloud[i].normal_z);
    EXPECT_GT(n.dot(p.normalized()), 0.98);     // outward
    EXPECT_GT(n.dot(cam.position() - p), 0.0);  // facing the camera
  }
  // The centre pixel hits the sphere's near pole at depth 0.9.
  int tri = -1;
  EXPECT_NEAR(caster.cast({0, 0, 1}, {0, 0, -1}, &tri), 0.9, 1e-3);
  EXPECT_GE(tri, 0);
  EXPECT_TRUE(std::isinf(caster.cast({0, 0, 1}, {0, 0, 1}, &tri)));
  EXPECT_EQ(tri, -1);
}

TEST(DepthCamera, NoiseIsSeededAndThreadCountFree) {
  RayCaster caster(make_plane(2, 2));
  DepthCamera cam;
  cam.intrinsics = CameraIntrinsics::from_fov(40, 30, 50);
  cam.pose = DepthCamera::look_at({0, 0, 1}, {0, 0, 0}, {0, 1, 0});
  cam.noise.sigma_at_1m = 0.002;
  const DepthView a = caster.render(cam, 1), b = caster.render(cam, 3);
  double spread = 0;
  for (size_t i = 0; i < a.depth.size(); ++i) {
    EXPECT_EQ(a.depth[i], b.depth[i]);
    spread += std::fabs(a.cloud[i].z);
  }
  EXPECT_GT(spread / static_cast<double>(a.depth.size()),
            1e-4);  // noise moved points off the plane
  cam.noise.seed = 2;
  const DepthView c = caster.render(cam, 1);
  int differ = 0;
  for (size_t i = 0; i < a.depth.size(); ++i) differ += a.depth[i] != c.depth[i];
  EXPECT_GT(differ, 100);
}

TEST(Scene, TabletopIsDeterministicAndObjectsDoNotOverlap) {
  TabletopOptions o;
  o.seed = 11;
  const TabletopScene a = make_tabletop_scene(o), b = make_tabletop_scene(o);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  EXPECT_GE(a.objects.size(), 3u);
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_TRUE(a.objects[i].pose.isApprox(b.objects[i].pose));
    // Resting on the table.
    EXPECT_NEAR(a.objects[i].mesh.bounds().min().z(), 0.0, 1e-6);
    for (size_t j = 0; j < i; ++j) {
      const Eigen::Vector2d d =
          (a.objects[i].pose.translation() - a.objects[j].pose.translation()).head<2>();
      EXPECT_GT(d.norm(), 0.03);
    }
  }
  EXPECT_NO_THROW(a.combined().validate());
}

}  // namespace
}  // namespace dome::sim
