// GPD .cfg parsing: values, vectors, comments, warnings for unknown keys,
// errors naming file and line for malformed values.
#include "dome/detect/config.hpp"

#include <fstream>

#include "dome/engine/error.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

TEST(GpdConfig, ReadsKeysVectorsAndComments) {
  DetectorConfig c;
  std::vector<std::string> warn;
  parse_gpd_config(
      "# GPD style\n"
      "camera_position = 0.1 -0.2 0.3   # trailing comment\n"
      "workspace = -0.5 0.5 -0.4 0.4 0 1\n"
      "voxelize = 0\nvoxel_size = 0.005\nnum_samples = 77\nnum_threads = 3\n"
      "nn_radius = 0.02\nnum_orientations = 4\nhand_axes = 2\ndeepen_hand = 0\n"
      "friction_coeff = 25\nmin_viable = 4\nmin_aperture = 0.01\nmax_aperture = 0.07\n"
      "min_inliers = 2\nnum_selected = 9\nfinger_width = 0.012\nhand_outer_diameter = 0.13\n"
      "hand_depth = 0.05\nhand_height = 0.025\ninit_bite = 0.015\nvolume_width = 0.11\nimage_size "
      "= 60\n"
      "plot_normals = 0\nsome_new_key = 1\n",
      "t.cfg", ".", c, warn);
  ASSERT_EQ(c.camera_positions.size(), 1u);
  EXPECT_DOUBLE_EQ(c.camera_positions[0].y(), -0.2);
  EXPECT_DOUBLE_EQ(c.workspace.v[2], -0.4);
  EXPECT_FALSE(c.voxelize);
  EXPECT_DOUBLE_EQ(c.voxel_size, 0.005);
  EXPECT_EQ(c.num_samples, 77);
  EXPECT_EQ(c.num_threads, 3);
  EXPECT_EQ(c.num_orientations, 4);
  EXPECT_FALSE(c.deepen_hand);
  EXPECT_DOUBLE_EQ(c.friction_coeff, 25);
  EXPECT_EQ(c.min_viable, 4);
  EXPECT_EQ(c.min_inliers, 2);
  EXPECT_EQ(c.num_selected, 9);
  EXPECT_DOUBLE_EQ(c.hand.finger_width, 0.012);
  EXPECT_DOUBLE_EQ(c.hand.init_bite, 0.015);
  EXPECT_DOUBLE_EQ(c.image.volume_width, 0.11);
  ASSERT_EQ(warn.size(), 1u);  // plot_normals is silently accepted
  EXPECT_NE(warn[0].find("some_new_key"), std::string::npos);
  EXPECT_NO_THROW(c.validate());
}

TEST(GpdConfig, MalformedValuesNameTheLine) {
  DetectorConfig c;
  std::vector<std::string> warn;
  try {
    parse_gpd_config("num_samples = 10\nworkspace = 1 2 3\n", "bad.cfg", ".", c, warn);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.cfg:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_gpd_config("voxel_size = abc\n", "b.cfg", ".", c, warn), Error);
  EXPECT_THROW(parse_gpd_config("just text\n", "b.cfg", ".", c, warn), Error);
  EXPECT_THROW(parse_gpd_config("num_samples = 1.5\n", "b.cfg", ".", c, warn), Error);
  EXPECT_THROW(read_gpd_config("/nonexistent/x.cfg", c, warn), Error);
}

TEST(GpdConfig, IncludedGeometryFileIsRead) {
  const std::string dir = test::data_dir();
  {
    std::ofstream(dir + "/hand.cfg") << "finger_width = 0.015\nhand_depth = 0.07\n";
    std::ofstream(dir + "/main.cfg") << "hand_geometry_filename = hand.cfg\nnum_samples = 5\n";
  }
  DetectorConfig c;
  std::vector<std::string> warn;
  read_gpd_config(dir + "/main.cfg", c, warn);
  EXPECT_DOUBLE_EQ(c.hand.finger_width, 0.015);
  EXPECT_DOUBLE_EQ(c.hand.hand_depth, 0.07);
  EXPECT_EQ(c.num_samples, 5);
  EXPECT_TRUE(warn.empty());
}

TEST(DetectorConfig, ValidateRejectsBadValues) {
  DetectorConfig c;
  c.num_samples = 0;
  EXPECT_THROW(c.validate(), Error);
  c = DetectorConfig();
  c.workspace.v[0] = 2;  // min > max
  EXPECT_THROW(c.validate(), Error);
  c = DetectorConfig();
  c.friction_coeff = 95;
  EXPECT_THROW(c.validate(), Error);
  c = DetectorConfig();
  c.camera_positions.clear();
  EXPECT_THROW(c.validate(), Error);
  EXPECT_THROW(pipeline_from_name("fast"), Error);
}

}  // namespace
}  // namespace dome::detect
