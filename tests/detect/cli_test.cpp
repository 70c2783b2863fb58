// `dome detect` and `dome demo` as a user runs them: outputs written, exit
// codes 0 / 1 (bad input).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "dome/detect/grasp_io.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

// Each test logs to its own file: ctest runs the tests of this binary as
// parallel processes, and a shared log would be overwritten under them.
std::string log_path() {
  return test::data_dir() + "/cli_" +
         testing::UnitTest::GetInstance()->current_test_info()->name() + ".log";
}

int run(const std::string& args) {
  const std::string cmd = test::cli() + " " + args + " > " + log_path() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(Cli, DetectOnKrylonWithBothPipelines) {
  DOME_REQUIRE_SHARED("data/gpd/krylon.pcd");
  const std::string cloud = test::shared_dir() + "/data/gpd/krylon.pcd";
  for (const char* p : {"gpd", "qd"}) {
    SCOPED_TRACE(p);
    const std::string json = test::data_dir() + "/krylon_" + p + ".json";
    const std::string png = test::data_dir() + "/krylon_" + p + ".png";
    const std::string csv = test::data_dir() + "/krylon_" + p + ".csv";
    ASSERT_EQ(run("detect " + cloud + " --pipeline " + p + " --classifier antipodal" +
                  (std::string(p) == "qd" ? " --proposals antipodal" : "") +
                  " --threads 2 --samples 200 --json " + json + " --png " + png + " --csv " + csv),
              0);
    const Detection d = read_json(json);
    EXPECT_FALSE(d.grasps.empty());
    EXPECT_EQ(d.metadata["pipeline"], p);
    EXPECT_EQ(d.metadata["classifier"], "antipodal");
    EXPECT_GT(d.timings.total, 0);
    EXPECT_TRUE(test::file_exists(png));
    EXPECT_TRUE(test::file_exists(csv));
  }
}

TEST(Cli, DetectOnKrylonWithWeightFilesAndAGpdConfig) {
  DOME_REQUIRE_SHARED("data/gpd/krylon.pcd");
  const std::string cloud = test::shared_dir() + "/data/gpd/krylon.pcd", dir = test::data_dir();
  ASSERT_EQ(run("random-weights --model lenet-15 -o " + dir + "/cli_l15.dome"), 0);
  ASSERT_EQ(run("random-weights --model lenet-4 -o " + dir + "/cli_l4.dome"), 0);
  ASSERT_EQ(run("random-weights --model psn-196 -o " + dir + "/cli_psn.dome"), 0);
  std::ofstream(dir + "/gpd.cfg")
      << "# a GPD configuration\ncamera_position = 0 0 0\nnum_samples = 60\n"
         "num_threads = 2\nworkspace = -1 1 -1 1 -1 1\nplot_normals = 0\n"
         "num_selected = 7\nunknown_key = 3\n";
  const std::string json = dir + "/krylon_w.json";
  ASSERT_EQ(run("detect " + cloud + " --config " + dir + "/gpd.cfg --weights " + dir +
                "/cli_l15.dome --json " + json),
            0);
  Detection d = read_json(json);
  EXPECT_EQ(d.grasps.size(), 7u);  // num_selected from the .cfg
  EXPECT_EQ(d.metadata["samples"], 60);
  EXPECT_EQ(d.metadata["classifier_trained"], false);
  std::ifstream log(log_path());
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("unknown_key"), std::string::npos);  // warned, not fatal
  EXPECT_NE(text.find("encode"), std::string::npos);       // stage timings printed
  ASSERT_EQ(run("detect " + cloud + " --pipeline qd --samples 100 --weights " + dir +
                "/cli_l4.dome --proposal-weights " + dir + "/cli_psn.dome --json " + json),
            0);
  d = read_json(json);
  EXPECT_FALSE(d.grasps.empty());
  EXPECT_EQ(d.metadata["proposal_trained"], false);
  // A 15-channel classifier in the quarter-dome pipeline is refused.
  EXPECT_EQ(run("detect " + cloud + " --pipeline qd --weights " + dir + "/cli_l15.dome"), 1);
}

TEST(Cli, BadInputExitsWithOne) {
  EXPECT_EQ(run("detect /nonexistent.pcd"), 1);
  EXPECT_EQ(run("detect"), 1);
  EXPECT_EQ(run("detect x.pcd --pipeline nope"), 1);
  EXPECT_EQ(run("detect x.pcd --threads two"), 1);
  EXPECT_EQ(run("detect x.pcd --bogus 1"), 1);
}

TEST(Cli, DemoWritesGraspsAndPicture) {
  // A folder whose parent does not exist yet (the README runs --out out/demo
  // in a fresh clone).
  const std::string out = test::data_dir() + "/demo-parent-" + std::to_string(::getpid()) + "/demo";
  ASSERT_EQ(run("demo --out " + out + " --samples 200"), 0);
  const Detection d = read_json(out + "/grasps.json");
  EXPECT_FALSE(d.grasps.empty());
  EXPECT_TRUE(test::file_exists(out + "/grasps.png"));
  EXPECT_TRUE(test::file_exists(out + "/scene.pcd"));
  // By default the demo scores with Dome's shipped, trained lenet-15.
  EXPECT_NE(d.metadata["classifier"].get<std::string>().find("lenet-15-relu.dwt"),
            std::string::npos);
  EXPECT_EQ(d.metadata["classifier_trained"], true);
}

TEST(Cli, ShippedNetworksAreChosenByName) {
  DOME_REQUIRE_SHARED("data/gpd/krylon.pcd");
  const std::string cloud = test::shared_dir() + "/data/gpd/krylon.pcd";
  const std::string json = test::data_dir() + "/krylon_shipped.json";
  ASSERT_EQ(
      run("detect " + cloud + " --classifier lenet-3 --samples 60 --threads 2 --json " + json), 0);
  Detection d = read_json(json);
  EXPECT_NE(d.metadata["classifier"].get<std::string>().find("lenet-3-relu.dwt"),
            std::string::npos);
  // The quarter-dome default: shipped psn-196 proposals and lenet-4.
  ASSERT_EQ(run("detect " + cloud + " --pipeline qd --samples 60 --threads 2 --json " + json), 0);
  d = read_json(json);
  EXPECT_NE(d.metadata["classifier"].get<std::string>().find("lenet-4-relu.dwt"),
            std::string::npos);
  EXPECT_EQ(d.metadata["proposal_trained"], true);
  // krylon.pcd sits around the origin, the camera too (GPD's default): the
  // proposal cube follows the cloud, so the shipped nets find grasps there.
  EXPECT_FALSE(d.grasps.empty());
  EXPECT_EQ(d.metadata["samples_outside_proposal_cube"].get<size_t>(), 0u);
  // Centred where the weight file says (0.5 m in front of the camera) the
  // cube holds no krylon point: a clear error, not an empty answer.
  EXPECT_EQ(run("detect " + cloud + " --pipeline qd --proposal-centre weights"), 1);
  EXPECT_EQ(run("detect " + cloud + " --pipeline qd --proposal-centre nowhere"), 1);
  // Weights trained for GPD's hand are refused for another gripper.
  EXPECT_EQ(run("detect " + cloud + " --gripper robotiq-2f85"), 1);
  EXPECT_EQ(run("detect " + cloud + " --classifier lenet-7"), 1);   // unknown
  EXPECT_EQ(run("detect " + cloud + " --proposals antipodal"), 1);  // gpd: no proposals
  EXPECT_EQ(run("detect " + cloud + " --classifier lenet-3 --weights x.dwt"), 1);  // both
}

}  // namespace
}  // namespace dome::detect
