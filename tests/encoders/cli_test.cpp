// `dome encode` on a cloud without normals (estimated and flipped) and on bad input.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dome/encoders/frames_io.hpp"
#include "dome/encoders/synthetic_scene.hpp"
#include "test_util.hpp"

namespace dome::test {
namespace {

int run(const std::string& args) {
  const int rc = std::system((cli() + " encode " + args + " > /dev/null 2>&1").c_str());
  return WEXITSTATUS(rc);
}

TEST(EncodeCommand, CloudWithoutNormalsAndFramesJson) {
  const SyntheticScene s = synthetic_scene(4000, 2, test_seed());
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < s.points.cols(); ++i)
    xyz.push_back({s.points(0, i), s.points(1, i), s.points(2, i)});
  const std::string pcd = data_dir() + "/synthetic_xyz.pcd";
  pcl::io::savePCDFileBinary(pcd, xyz);
  nlohmann::json frames = nlohmann::json::array();
  for (const HandFrame& f : synthetic_frames(s, 5, test_seed())) {
    nlohmann::json c;
    c["sample"] = {f.sample.x(), f.sample.y(), f.sample.z()};
    c["orientation"] = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
      c["orientation"].push_back({f.rotation(r, 0), f.rotation(r, 1), f.rotation(r, 2)});
    c["bottom"] = f.bottom;
    c["top"] = f.top;
    c["center"] = f.center;
    frames.push_back(c);
  }
  const std::string fj = data_dir() + "/synthetic_frames.json",
                    out = data_dir() + "/synthetic_3ch.u8";
  std::ofstream(fj) << nlohmann::json{{"candidates", frames}}.dump();
  ASSERT_EQ(run("--cloud " + pcd + " --frames " + fj + " --channels 3 --out " + out), 0);
  const auto images = read_gpd_images(out, 3);
  ASSERT_EQ(images.size(), 5u);
  int nonzero = 0;
  for (const auto& m : images) nonzero += cv::countNonZero(m.reshape(1));
  EXPECT_GT(nonzero, 0);

  EXPECT_EQ(run("--cloud " + pcd + " --frames " + fj + " --channels 7 --out " + out), 1);
  EXPECT_EQ(run("--cloud /nonexistent.pcd --frames " + fj + " --channels 3 --out " + out), 1);
  const std::string badj = data_dir() + "/bad_frames.json";
  std::ofstream(badj) << R"({"candidates": [{"sample": [0, 0], "orientation": [], "bottom": 0}]})";
  EXPECT_EQ(run("--cloud " + pcd + " --frames " + badj + " --channels 3 --out " + out), 1);
}

}  // namespace
}  // namespace dome::test
