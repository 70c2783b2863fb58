// The dataset generator end to end at a tiny size: chunk files agree with
// the manifests, labels are 0/1 with both classes present, the held-out
// family appears only in test_family, a rerun skips finished chunks and a
// deleted chunk is regenerated identically. Also the simulated views.
#include "dome/train/generator.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dome/engine/error.hpp"
#include "dome/train/grippers.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace dome::train {
namespace {

std::vector<uint8_t> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

GeneratorConfig tiny(const std::string& dir) {
  GeneratorConfig c;
  c.out_dir = dir;
  c.outputs = {"lenet-3", "lenet-4", "psn-196"};
  c.train_objects = 3;
  c.val_objects = 1;
  c.test_objects = 1;
  c.family_objects = 1;
  c.views_per_object = 1;
  c.objects_per_chunk = 2;
  c.gpd_samples = 6;
  c.qd_samples = 2;
  c.threads = 2;
  c.segments = 16;
  return c;
}

TEST(Generator, TinyDatasetIsConsistentAndResumable) {
  const std::string dir = test::data_dir() + "/train-generator";
  fs::remove_all(dir);
  const GeneratorConfig c = tiny(dir);
  const GenerateResult r = generate_dataset(c);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(r.chunks, 5);  // train 2, val, test_instances, test_family
  size_t positives = 0, total = 0;
  for (const std::string model : {"lenet-3", "lenet-4", "psn-196"}) {
    const nlohmann::json m = read_json(fs::path(dir) / model / "manifest.json");
    EXPECT_EQ(m["format"], "dome-dataset");
    EXPECT_EQ(m["version"], 1);
    const int ch = m["channels"];
    EXPECT_EQ(ch, model == "lenet-4" ? 4 : 3);
    const size_t per_label = model == "psn-196" ? 196 : 1;
    EXPECT_EQ(m["kind"], model == "psn-196" ? "proposal" : "classifier");
    EXPECT_EQ(m["hand_geometry"]["hand_depth"], HandGeometry{}.hand_depth);
    EXPECT_EQ(m["families"]["held_out"], "mug");
    size_t n_all = 0;
    for (const auto& chunk : m["chunks"]) {
      const std::string name = chunk["name"];
      const size_t n = chunk["count"];
      n_all += n;
      EXPECT_EQ(slurp(fs::path(dir) / model / (name + ".images.u8")).size(), n * 60 * 60 * ch);
      const auto labels = slurp(fs::path(dir) / model / (name + ".labels.u8"));
      ASSERT_EQ(labels.size(), n * per_label);
      size_t pos = 0;
      for (uint8_t b : labels) {
        ASSERT_LE(b, 1);
        pos += b;
      }
      EXPECT_EQ(pos, chunk["positives"].get<size_t>());
      if (per_label == 1) {
        positives += pos;
        total += n;
      }
      const nlohmann::json marker = read_json(fs::path(dir) / model / (name + ".json"));
      for (const auto& o : marker["objects"])
        EXPECT_EQ(o["family"] == "mug", chunk["split"] == "test_family") << name;
    }
    EXPECT_EQ(m["shapes"]["images"][0].get<size_t>(), n_all);
  }
  EXPECT_GT(total, 0u);
  EXPECT_GT(positives, 0u);
  EXPECT_LT(positives, total);

  // Resume: everything is skipped; a deleted chunk comes back byte-identical.
  const fs::path img = fs::path(dir) / "lenet-3" / "val-0000.images.u8";
  const auto before = slurp(img);
  EXPECT_EQ(generate_dataset(c).skipped, 5);
  fs::remove(fs::path(dir) / "lenet-3" / "val-0000.json");
  const GenerateResult again = generate_dataset(c);
  EXPECT_EQ(again.chunks, 1);
  EXPECT_EQ(slurp(img), before);
  // A different configuration in the same folder is refused.
  GeneratorConfig other = c;
  other.gpd_samples = 7;
  EXPECT_THROW(generate_dataset(other), Error);
}

TEST(Generator, RejectsBadConfigurations) {
  GeneratorConfig c = tiny(test::data_dir() + "/train-bad");
  c.outputs = {"lenet-7"};
  EXPECT_THROW(generate_dataset(c), Error);
  c = tiny(test::data_dir() + "/train-bad");
  c.holdout_family = "teapot";
  EXPECT_THROW(generate_dataset(c), Error);
  c = tiny(test::data_dir() + "/train-bad");
  c.train_objects = 0;
  EXPECT_THROW(generate_dataset(c), Error);
  EXPECT_THROW(gripper_by_name("hook"), Error);
}

TEST(Views, CameraOnTheSphereSeesTheObject) {
  const sim::MeshObject o = sim::make_object("cylinder", 4, sim::SizeRange{}, 16);
  ViewParams p;
  for (bool table : {false, true}) {
    p.table = table;
    for (int v = 0; v < 3; ++v) {
      const SimulatedView view = render_view(o, p, 4, v);
      const Eigen::Vector3d centre = view.object.bounds().center().cast<double>();
      EXPECT_NEAR((view.camera.position() - centre).norm(), p.distance, 1e-9);
      EXPECT_GT(view.rendered_points, 100u);
      if (table) {
        EXPECT_NEAR(view.object.bounds().min().z(), 0.0, 1e-6);
        EXPECT_GT(view.camera.position().z(), 0.0);
      }
      // Noisy depths: points lie near but not exactly on the true surface.
      size_t finite = 0;
      for (const auto& q : view.input.cloud.points) finite += std::isfinite(q.x);
      EXPECT_GE(finite, view.rendered_points);
    }
  }
  // Same seed and view: the same cloud.
  const SimulatedView a = render_view(o, p, 9, 1), b = render_view(o, p, 9, 1);
  ASSERT_EQ(a.input.cloud.size(), b.input.cloud.size());
  for (size_t i = 0; i < a.input.cloud.size(); ++i)
    if (std::isfinite(a.input.cloud.points[i].x))
      ASSERT_EQ(a.input.cloud.points[i].x, b.input.cloud.points[i].x);
}

}  // namespace
}  // namespace dome::train

namespace dome::train {
namespace {

TEST(Grippers, RobotiqGeometryAndObjectSizes) {
  const Gripper g = gripper_by_name("robotiq-2f85");
  EXPECT_NEAR(g.hand.hand_outer_diameter - 2 * g.hand.finger_width, 0.085, 1e-12);
  const sim::SizeRange r = sim::SizeRange::for_hand(g.hand, g.max_aperture);
  EXPECT_NEAR(r.min_extent, 0.01, 1e-12);
  EXPECT_NEAR(r.max_extent, 0.07, 1e-12);
  // The image volume follows the hand: aperture x finger length x hand height.
  EXPECT_DOUBLE_EQ(g.image.volume_depth, g.hand.hand_depth);
  EXPECT_DOUBLE_EQ(g.image.volume_height, g.hand.hand_height);
  const Gripper d = gripper_by_name("gpd-default");
  EXPECT_DOUBLE_EQ(d.hand.hand_depth, HandGeometry{}.hand_depth);
}

}  // namespace
}  // namespace dome::train
