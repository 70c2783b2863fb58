// The detector end to end on synthetic scenes: determinism across thread
// counts and concurrent calls, JSON round trip, antipodal grasps on a box.
#include "dome/detect/detector.hpp"

#include <thread>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/grasp_io.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/encoders/proposal_maps.hpp"
#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

struct Scene {
  InputCloud input;
  DetectorConfig cfg;
};

Scene tabletop(uint64_t seed) {
  sim::TabletopOptions so;
  so.seed = seed;
  so.num_objects = 4;
  so.intrinsics = sim::CameraIntrinsics::from_fov(160, 120, 58);
  const sim::TabletopScene scene = sim::make_tabletop_scene(so);
  const sim::RayCaster caster(scene.combined());
  Scene s;
  s.input.cloud = caster.render(scene.camera, 1).cloud;
  s.input.source = "test scene";
  s.cfg.camera_positions = {scene.camera.position()};
  s.cfg.camera_rotation = scene.camera.pose.linear();
  const auto ws = scene.workspace();
  s.cfg.workspace = {
      {ws.min().x(), ws.max().x(), ws.min().y(), ws.max().y(), ws.min().z(), ws.max().z()}};
  s.cfg.num_samples = 150;
  s.cfg.qd_samples = 60;
  s.cfg.seed = test::test_seed();
  return s;
}

void expect_same(const Detection& a, const Detection& b) {
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_EQ(a.grasps[i].sample_index, b.grasps[i].sample_index) << i;
    EXPECT_EQ(a.grasps[i].orientation_index, b.grasps[i].orientation_index) << i;
    EXPECT_EQ(a.grasps[i].score, b.grasps[i].score) << i;
    EXPECT_TRUE(a.grasps[i].hand.rotation == b.grasps[i].hand.rotation) << i;
    EXPECT_EQ(a.grasps[i].hand.top, b.grasps[i].hand.top) << i;
  }
}

TEST(Detector, SameResultForEveryThreadCount) {
  SCOPED_TRACE("seed " + std::to_string(test::test_seed()));
  for (Pipeline p : {Pipeline::Gpd, Pipeline::QuarterDome}) {
    Scene s = tabletop(3);
    s.cfg.pipeline = p;
    s.cfg.num_threads = 1;
    const Detection one = Detector(s.cfg).detect(s.input);
    s.cfg.num_threads = 3;
    const Detection three = Detector(s.cfg).detect(s.input);
    EXPECT_FALSE(one.grasps.empty()) << pipeline_name(p);
    expect_same(one, three);
  }
}

TEST(Detector, ConcurrentCallsOnOneDetectorMatchSequential) {
  Scene a = tabletop(5), b = tabletop(6);
  a.cfg.num_threads = 2;
  const Detector det(a.cfg);
  const Detection seq_a = det.detect(a.input), seq_b = det.detect(b.input);
  std::vector<Detection> par(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back(
        [&, t] { par[static_cast<size_t>(t)] = det.detect(t % 2 ? b.input : a.input); });
  for (auto& t : threads) t.join();
  for (int t = 0; t < 4; ++t) expect_same(par[static_cast<size_t>(t)], t % 2 ? seq_b : seq_a);
}

TEST(Detector, JsonRoundTrip) {
  Scene s = tabletop(7);
  const Detection d = Detector(s.cfg).detect(s.input);
  ASSERT_FALSE(d.grasps.empty());
  const std::string path = test::data_dir() + "/roundtrip.json";
  write_json(d, path);
  const Detection r = read_json(path);
  ASSERT_EQ(r.grasps.size(), d.grasps.size());
  for (size_t i = 0; i < d.grasps.size(); ++i) {
    const Grasp &g = d.grasps[i], &h = r.grasps[i];
    EXPECT_LT((g.position() - h.position()).norm(), 1e-12);
    EXPECT_LT((g.center() - h.center()).norm(), 1e-12);
    EXPECT_LT((g.hand.rotation - h.hand.rotation).norm(), 1e-12);
    EXPECT_EQ(g.score, h.score);
    EXPECT_EQ(g.width, h.width);
    EXPECT_EQ(g.sample_index, h.sample_index);
    EXPECT_EQ(g.pipeline, h.pipeline);
    EXPECT_EQ(g.weights, h.weights);
    // The quaternion written is the rotation's.
    EXPECT_LT((g.quaternion().toRotationMatrix() - h.hand.rotation).norm(), 1e-9);
  }
  EXPECT_EQ(r.timings.stages.size(), d.timings.stages.size());
  EXPECT_DOUBLE_EQ(r.timings.total, d.timings.total);
  EXPECT_EQ(r.metadata["pipeline"], "gpd");
  // Scores are probabilities and best first.
  for (size_t i = 0; i < d.grasps.size(); ++i) {
    EXPECT_GE(d.grasps[i].score, 0);
    EXPECT_LE(d.grasps[i].score, 1);
    if (i) EXPECT_GE(d.grasps[i - 1].score, d.grasps[i].score);
  }
}

TEST(Detector, ReadJsonRejectsBadFiles) {
  const std::string path = test::data_dir() + "/bad.json";
  std::ofstream(path) << "{\"grasps\": [{\"position\": [0, 0]}]}";
  EXPECT_THROW(read_json(path), Error);
  std::ofstream(path) << "not json";
  EXPECT_THROW(read_json(path), Error);
  EXPECT_THROW(read_json(test::data_dir() + "/missing.json"), Error);
}

// A box seen from two sides is grasped antipodally across its faces.
TEST(Antipodal, BoxFacesAreAntipodal) {
  std::vector<Eigen::Vector3f> p, n;
  // Two parallel 4 x 4 cm faces 4 cm apart (x = +-0.02), normals outward.
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const float y = -0.02f + 0.002f * i, z = -0.02f + 0.002f * j;
      p.emplace_back(-0.02f, y, z), n.emplace_back(-1.f, 0.f, 0.f);
      p.emplace_back(0.02f, y, z), n.emplace_back(1.f, 0.f, 0.f);
    }
  const ProcessedCloud cloud = make_processed(p, n, {Eigen::Vector3d(0, 0, 1)});
  // Hand approaching along -z... with the closing direction along x.
  Eigen::Matrix3f R;
  R.col(0) = Eigen::Vector3f(0, 0, -1);
  R.col(1) = Eigen::Vector3f(1, 0, 0);
  R.col(2) = R.col(0).cross(R.col(1));
  std::vector<int> all(p.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  HandPoints pts;
  const Eigen::Vector3f sample(0, 0, 0.0f);
  pts.build(cloud, all, sample, R, 0.02);
  HandGeometry hand;
  std::vector<int> inside;
  const double width = closing_region(pts, hand, -0.03, 0.03, 0.0, inside);
  EXPECT_NEAR(width, 0.04, 1e-6);
  const AntipodalResult a = antipodal_test(cloud, pts, inside, R, {});
  EXPECT_TRUE(a.full(6)) << a.left_viable << " " << a.right_viable;
  EXPECT_DOUBLE_EQ(a.score(6), 1.0);
  // Normals tilted 30 degrees (outside the 20 degree cone) are not viable.
  for (auto& v : n) v = (v + Eigen::Vector3f(0, 0, 0.5774f)).normalized();
  const ProcessedCloud tilted = make_processed(p, n, {Eigen::Vector3d(0, 0, 1)});
  const AntipodalResult b = antipodal_test(tilted, pts, inside, R, {});
  EXPECT_FALSE(b.half(6));
}

TEST(Detector, BadInputIsAnError) {
  DetectorConfig c;
  c.classifier_weights = "/nonexistent.dome";
  EXPECT_THROW(Detector{c}, Error);
  InputCloud empty;
  empty.source = "empty";
  empty.cloud.points.resize(3);
  for (auto& p : empty.cloud.points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(Detector(DetectorConfig()).detect(empty), Error);
  EXPECT_THROW(load_cloud("/nonexistent.pcd"), Error);
  const std::string txt = test::data_dir() + "/cloud.xyz";
  std::ofstream(txt) << "1 2 3\n";
  EXPECT_THROW(load_cloud(txt), Error);
  const std::string bad = test::data_dir() + "/bad.pcd";
  std::ofstream(bad) << "garbage\n";
  EXPECT_THROW(load_cloud(bad), Error);
}

}  // namespace
}  // namespace dome::detect

namespace dome::detect {
namespace {

void expect_load_error(const std::string& name, const std::string& content) {
  const std::string path = test::data_dir() + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
  EXPECT_THROW(load_cloud(path), Error) << name;
}

TEST(CloudIo, MalformedFilesAreErrorsNotCrashes) {
  expect_load_error("g.pcd", "garbage\n");
  expect_load_error("n.pcd",
                    "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  expect_load_error(
      "t.pcd",
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\nabc");
  expect_load_error("e.pcd",
                    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nPOINTS 0\nDATA ascii\n");
  expect_load_error("g.ply", "garbage\n");
  expect_load_error("v.ply", "ply\nformat ascii 1.0\nelement face 1\nend_header\n");
}

TEST(CloudIo, ReadsAsciiPcdAndPlyWithAndWithoutNormals) {
  const std::string pcd = test::data_dir() + "/ok.pcd";
  std::ofstream(pcd)
      << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0.1 0.2 0.3\nnan nan nan\n";
  const InputCloud a = load_cloud(pcd);
  EXPECT_EQ(a.cloud.size(), 2u);
  EXPECT_FALSE(a.has_normals);
  EXPECT_FLOAT_EQ(a.cloud[0].y, 0.2f);
  const std::string ply = test::data_dir() + "/ok.ply";
  std::ofstream(ply)
      << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
         "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n"
         "0 0 1 0 0 -1\n0.01 0 1 0 0 -1\n";
  const InputCloud b = load_cloud(ply);
  EXPECT_EQ(b.cloud.size(), 2u);
  EXPECT_TRUE(b.has_normals);
  EXPECT_FLOAT_EQ(b.cloud[1].normal_z, -1.f);
}

}  // namespace
}  // namespace dome::detect

namespace dome::detect {
namespace {

// Random (untrained) weights plug into both pipelines; the output says so,
// and results stay identical across thread counts.
TEST(Detector, UntrainedNetworksPlugInAndAreMarked) {
  const std::string dir = test::data_dir();
  random_weights(models::lenet(15, false), 1).write(dir + "/l15.dome");
  random_weights(models::lenet(3, false), 1).write(dir + "/l3.dome");
  random_weights(models::lenet(4, false), 1).write(dir + "/l4.dome");
  random_weights(models::psn196(false), 1).write(dir + "/psn.dome");
  Scene s = tabletop(9);
  s.cfg.num_samples = 40;
  s.cfg.classifier_weights = dir + "/l3.dome";
  const Detection g = Detector(s.cfg).detect(s.input);
  ASSERT_FALSE(g.grasps.empty());
  EXPECT_EQ(g.metadata["classifier_trained"], false);
  EXPECT_NE(g.metadata["notes"].get<std::string>().find("UNTRAINED"), std::string::npos);
  EXPECT_NE(g.grasps[0].weights.find("(untrained)"), std::string::npos);
  s.cfg.pipeline = Pipeline::QuarterDome;
  s.cfg.classifier_weights = dir + "/l4.dome";
  s.cfg.proposal_weights = dir + "/psn.dome";
  s.cfg.num_threads = 1;
  const Detection q1 = Detector(s.cfg).detect(s.input);
  s.cfg.num_threads = 2;
  const Detection q2 = Detector(s.cfg).detect(s.input);
  ASSERT_FALSE(q1.grasps.empty());
  EXPECT_EQ(q1.metadata["proposal_trained"], false);
  expect_same(q1, q2);
  {
    // Concurrent calls share one detector and its networks' packed weights.
    const Detector shared(s.cfg);
    std::vector<Detection> par(3);
    std::vector<std::thread> threads;
    for (size_t t = 0; t < par.size(); ++t)
      threads.emplace_back([&, t] { par[t] = shared.detect(s.input); });
    for (auto& t : threads) t.join();
    for (const auto& d : par) expect_same(d, q1);
  }
  for (const auto& gr : q1.grasps) {
    EXPECT_GE(gr.score, 0);
    EXPECT_LE(gr.score, 1);
    EXPECT_EQ(gr.pipeline, "qd");
  }
  // Wrong model for the pipeline: a clear error.
  s.cfg.classifier_weights = dir + "/l15.dome";
  EXPECT_THROW(Detector{s.cfg}, Error);
  s.cfg.pipeline = Pipeline::Gpd;
  s.cfg.classifier_weights = dir + "/l4.dome";
  s.cfg.proposal_weights.clear();
  EXPECT_THROW(Detector{s.cfg}, Error);
}

}  // namespace
// The quarter dome draws its samples among the points its proposal cube
// holds: a weight file whose recorded cube lies elsewhere gives a clear error
// with proposal_centre = weights, and the cube follows the cloud by default.
TEST(Detector, QuarterDomeSamplesLieInsideTheProposalCube) {
  const std::string dir = test::data_dir();
  WeightFile psn = random_weights(models::psn196(false), 1);
  ProposalEncoderParams far;
  far.cube_extent = 0.2;
  far.point_of_interest = Eigen::Vector3d(5, 5, 5);  // camera frame: nowhere near
  record_proposal_encoder(psn.metadata, far);
  psn.write(dir + "/psn_far.dome");
  random_weights(models::lenet(4, false), 1).write(dir + "/l4_cube.dome");
  Scene s = tabletop(5);
  s.cfg.pipeline = Pipeline::QuarterDome;
  s.cfg.proposal_weights = dir + "/psn_far.dome";
  s.cfg.classifier_weights = dir + "/l4_cube.dome";
  s.cfg.qd_samples = 80;
  const Detection d = Detector(s.cfg).detect(s.input);
  // A 0.2 m cube on the centroid holds part of the scene only; every sample is in it.
  const size_t inside = d.metadata["points_inside_proposal_cube"].get<size_t>();
  const size_t outside = d.metadata["points_outside_proposal_cube"].get<size_t>();
  EXPECT_GT(inside, 0u);
  EXPECT_GT(outside, 0u);
  EXPECT_EQ(d.metadata["samples"].get<size_t>(), 80u);
  EXPECT_EQ(d.metadata["samples_outside_proposal_cube"].get<size_t>(), 0u);
  s.cfg.proposal_centre = DetectorConfig::ProposalCentre::Weights;
  try {
    Detector(s.cfg).detect(s.input);
    ADD_FAILURE() << "expected an error: no point inside the recorded cube";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("proposal net's cube"), std::string::npos) << e.what();
  }
}

// The quarter dome with both networks computes normals only near its placed
// hands: the same grasps (scores, poses, contact counts) as with every normal.
TEST(Detector, NormalsOnDemandGiveTheSameGrasps) {
  const std::string dir = test::data_dir();
  random_weights(models::lenet(4, false), 3).write(dir + "/l4_nod.dome");
  random_weights(models::psn196(false), 3).write(dir + "/psn_nod.dome");
  Scene s = tabletop(21);
  s.cfg.pipeline = Pipeline::QuarterDome;
  s.cfg.classifier_weights = dir + "/l4_nod.dome";
  s.cfg.proposal_weights = dir + "/psn_nod.dome";
  s.cfg.qd_samples = 120;
  const Detector det(s.cfg);
  const Detection lazy = det.detect(s.input);
  ASSERT_TRUE(lazy.metadata.contains("normals_computed"));
  Timings t;
  const ProcessedCloud full = preprocess(s.input, s.cfg, t);
  EXPECT_LT(lazy.metadata["normals_computed"].get<size_t>(), full.size());
  const Detection eager = det.detect(full);
  EXPECT_FALSE(eager.metadata.contains("normals_computed"));
  ASSERT_FALSE(lazy.grasps.empty());
  expect_same(lazy, eager);
  for (size_t i = 0; i < lazy.grasps.size(); ++i) {
    EXPECT_EQ(lazy.grasps[i].left_viable, eager.grasps[i].left_viable) << i;
    EXPECT_EQ(lazy.grasps[i].right_viable, eager.grasps[i].right_viable) << i;
  }
  // A cloud preprocessed without normals still works with the gpd pipeline
  // (which needs them all) and gives what the full cloud gives.
  const ProcessedCloud deferred = preprocess(s.input, s.cfg, t, {}, true);
  EXPECT_TRUE(deferred.normals.empty());
  s.cfg.pipeline = Pipeline::Gpd;
  s.cfg.classifier_weights.clear();
  s.cfg.proposal_weights.clear();
  const Detector gpd(s.cfg);
  expect_same(gpd.detect(deferred), gpd.detect(full));
}

}  // namespace dome::detect
