// The quarter dome's SIMD push (pushed_grasp_local) against the plain
// reference (pushed_grasp): the same grasps, bit for bit, for every
// orientation at samples of a synthetic tabletop.
#include "dome/detect/quarter_dome.hpp"

#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/detect/timings.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

TEST(QuarterDome, LocalPushIsIdenticalToReference) {
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  sim::TabletopOptions so;
  so.seed = test::test_seed();
  so.num_objects = 4;
  so.intrinsics = sim::CameraIntrinsics::from_fov(160, 120, 58);
  const sim::TabletopScene scene = sim::make_tabletop_scene(so);
  const sim::RayCaster caster(scene.combined());
  InputCloud in;
  in.cloud = caster.render(scene.camera, 1).cloud;
  DetectorConfig cfg;
  cfg.camera_positions = {scene.camera.position()};
  cfg.camera_rotation = scene.camera.pose.linear();
  const auto ws = scene.workspace();
  cfg.workspace = {
      {ws.min().x(), ws.max().x(), ws.min().y(), ws.max().y(), ws.min().z(), ws.max().z()}};
  Timings t;
  const ProcessedCloud cloud = preprocess(in, cfg, t);
  ASSERT_GT(cloud.size(), 1000u);
  const auto orientations = dome_orientations(cfg.camera_rotation);
  const std::vector<int> samples = draw_samples(cloud.size(), 40, test::test_seed());
  QdScratch s;
  std::vector<int> nbh;
  std::vector<float> d2;
  int grasps = 0, viable = 0;
  for (int si : samples) {
    gather_for_push(cloud, si, cfg.hand, s);
    cloud.radius_search(cloud.points[static_cast<size_t>(si)], hand_reach(cfg.hand), nbh, d2);
    ASSERT_EQ(s.local.count, nbh.size());
    for (size_t o = 0; o < orientations.size(); ++o) {
      Grasp a, b;
      const bool ra = pushed_grasp(cloud, si, nbh, orientations[o], cfg, a);
      const bool rb = pushed_grasp_local(cloud, si, orientations[o], cfg, s, b);
      ASSERT_EQ(ra, rb) << "sample " << si << " orientation " << o;
      if (!ra) continue;
      ++grasps;
      viable += a.left_viable + a.right_viable > 0;
      EXPECT_EQ(a.hand.top, b.hand.top) << si << " " << o;
      EXPECT_EQ(a.hand.bottom, b.hand.bottom) << si << " " << o;
      EXPECT_EQ(a.width, b.width) << si << " " << o;
      EXPECT_EQ(a.left_viable, b.left_viable) << si << " " << o;
      EXPECT_EQ(a.right_viable, b.right_viable) << si << " " << o;
      EXPECT_TRUE(a.hand.rotation == b.hand.rotation);
      EXPECT_EQ(a.sample_index, b.sample_index);
    }
  }
  // The comparison covered real grasps, with contacts.
  EXPECT_GT(grasps, 100);
  EXPECT_GT(viable, 10);
}

}  // namespace
}  // namespace dome::detect
