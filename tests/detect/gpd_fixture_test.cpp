// Candidate generation against GPD's own hand frames on krylon
// (../shared/fixtures/gpd-krylon/frames.json): GPD's preprocessed cloud and
// sample points in, Dome's local frames and hand placements compared.
#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dome/detect/gpd_candidates.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

const char* kFrames = "fixtures/gpd-krylon/frames.json";
const char* kCloud = "fixtures/gpd-krylon/krylon_preprocessed_normals.f32";

ProcessedCloud gpd_cloud() {
  std::ifstream f(test::shared_dir() + "/" + kCloud, std::ios::binary);
  std::vector<float> raw(3366 * 6);
  f.read(reinterpret_cast<char*>(raw.data()),
         static_cast<std::streamsize>(raw.size() * sizeof(float)));
  EXPECT_TRUE(f.good());
  std::vector<Eigen::Vector3f> p, n;
  for (size_t i = 0; i < 3366; ++i) {
    p.emplace_back(raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]);
    n.emplace_back(raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]);
  }
  return make_processed(p, n, {Eigen::Vector3d::Zero()});
}

Eigen::Matrix3d mat(const nlohmann::json& rows) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m(r, c) = rows[static_cast<size_t>(r)][static_cast<size_t>(c)].get<double>();
  return m;
}

nlohmann::json frames() {
  std::ifstream f(test::shared_dir() + "/" + kFrames);
  return nlohmann::json::parse(f);
}

TEST(GpdFixture, LocalFramesMatchGpd) {
  DOME_REQUIRE_SHARED(kFrames);
  DOME_REQUIRE_SHARED(kCloud);
  const ProcessedCloud cloud = gpd_cloud();
  const auto j = frames();
  double worst = 0;
  for (const auto& c : j["candidates"]) {
    const int idx = c["sample_cloud_index"].get<int>();
    const LocalFrame f = estimate_local_frame(cloud, cloud.points[static_cast<size_t>(idx)], 0.01);
    const Eigen::Matrix3d gpd = mat(c["local_frame_normal_binormal_curvature_axis_columns"]);
    // Normal: same direction. Curvature axis: an eigenvector, so up to sign
    // (the binormal flips with it).
    const double normal_dot = f.normal().dot(gpd.col(0));
    const double axis_dot = std::fabs(f.curvature_axis().dot(gpd.col(2)));
    worst =
        std::max({worst, std::acos(std::min(1.0, normal_dot)), std::acos(std::min(1.0, axis_dot))});
  }
  RecordProperty("worst_angle_deg", std::to_string(worst * 180 / M_PI));
  std::printf("local frames: worst angle to GPD's over 64 fixtures %.3g deg\n", worst * 180 / M_PI);
  EXPECT_LT(worst * 180 / M_PI, 0.1);
}

TEST(GpdFixture, HandPlacementsMatchGpd) {
  DOME_REQUIRE_SHARED(kFrames);
  DOME_REQUIRE_SHARED(kCloud);
  const ProcessedCloud cloud = gpd_cloud();
  const auto j = frames();
  DetectorConfig cfg;
  ThreadPool pool(1);
  std::vector<int> samples;
  for (const auto& s : j["sample_indices"]) samples.push_back(s.get<int>());
  const std::vector<Grasp> all = gpd_candidates(cloud, samples, cfg, pool);
  int found = 0, same_placement = 0, same_depth = 0;
  double worst_rot = 0, worst_pos = 0;
  for (const auto& c : j["candidates"]) {
    const int idx = c["sample_cloud_index"].get<int>();
    const int orient = c["index_in_hand_set"].get<int>();
    const Eigen::Matrix3d R = mat(c["orientation"]);
    // The candidate Dome made at the same sample and orientation index; with
    // the curvature axis' sign free, GPD's orientation k may be Dome's k or
    // its mirror, so match by rotation (approach and |axis|).
    const Grasp* best = nullptr;
    double best_err = 1e9;
    for (const auto& g : all) {
      if (g.sample_index != idx) continue;
      const double err =
          (g.hand.approach() - R.col(0)).norm() + (1 - std::fabs(g.hand.axis().dot(R.col(2))));
      if (err < best_err) best_err = err, best = &g;
    }
    if (!best || best_err > 1e-3) continue;
    ++found;
    worst_rot = std::max(worst_rot, best_err);
    const bool same_hand = std::fabs(best->hand.center - c["center"].get<double>()) < 1e-9;
    same_placement += same_hand || best->finger_placement == c["finger_placement_index"].get<int>();
    const bool depth = std::fabs(best->hand.top - c["top"].get<double>()) < 1e-9;
    same_depth += depth;
    // Compare positions only where the hand choice agrees: the position depends
    // on the frame's sign through the binormal.
    if (same_hand && depth) {
      Eigen::Vector3d pos(c["position"][0].get<double>(), c["position"][1].get<double>(),
                          c["position"][2].get<double>());
      worst_pos = std::max(worst_pos, (best->position() - pos).norm());
    }
  }
  std::printf(
      "GPD fixtures: %d of 64 found by rotation (worst error %.2g), same placement %d, same depth "
      "%d, "
      "worst position %.3g m\n",
      found, worst_rot, same_placement, same_depth, worst_pos);
  EXPECT_EQ(found, 64);
  EXPECT_EQ(same_placement, found);
  EXPECT_EQ(same_depth, found);
  EXPECT_LT(worst_pos, 1e-5);
}

TEST(GpdFixture, CandidateCountCloseToGpd) {
  DOME_REQUIRE_SHARED(kFrames);
  DOME_REQUIRE_SHARED(kCloud);
  const ProcessedCloud cloud = gpd_cloud();
  const auto j = frames();
  DetectorConfig cfg;
  ThreadPool pool(2);
  std::vector<int> samples;
  for (const auto& s : j["sample_indices"]) samples.push_back(s.get<int>());
  std::vector<Grasp> all = gpd_candidates(cloud, samples, cfg, pool);
  size_t kept = 0;
  for (const auto& g : all) kept += g.width >= cfg.min_aperture && g.width <= cfg.max_aperture;
  const int gpd = j["total_candidates"].get<int>();
  std::printf("candidates after the aperture filter: Dome %zu, GPD %d\n", kept, gpd);
  EXPECT_EQ(static_cast<int>(kept), gpd);
}

}  // namespace
}  // namespace dome::detect
