// `dome detect` and `dome demo` as a user runs them: outputs written, exit
// codes 0 / 1 (bad input).
#include <sys/wait.h>

#include <cstdlib>

#include "dome/detect/grasp_io.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

int run(const std::string& args) {
  const std::string cmd = test::cli() + " " + args + " > " + test::data_dir() + "/cli.log 2>&1";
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
    ASSERT_EQ(run("detect " + cloud + " --pipeline " + p +
                  " --classifier antipodal --threads 2 --samples 200 --json " + json + " --png " +
                  png + " --csv " + csv),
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

TEST(Cli, BadInputExitsWithOne) {
  EXPECT_EQ(run("detect /nonexistent.pcd"), 1);
  EXPECT_EQ(run("detect"), 1);
  EXPECT_EQ(run("detect x.pcd --pipeline nope"), 1);
  EXPECT_EQ(run("detect x.pcd --threads two"), 1);
  EXPECT_EQ(run("detect x.pcd --bogus 1"), 1);
}

TEST(Cli, DemoWritesGraspsAndPicture) {
  const std::string out = test::data_dir() + "/demo";
  ASSERT_EQ(run("demo --out " + out + " --samples 200"), 0);
  const Detection d = read_json(out + "/grasps.json");
  EXPECT_FALSE(d.grasps.empty());
  EXPECT_TRUE(test::file_exists(out + "/grasps.png"));
  EXPECT_TRUE(test::file_exists(out + "/scene.pcd"));
}

}  // namespace
}  // namespace dome::detect
