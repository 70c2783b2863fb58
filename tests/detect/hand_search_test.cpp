// The SIMD hand search of detect/gpd_candidates.cpp against the scalar
// building blocks it replaced (detect/hand_points.hpp, antipodal_test): the
// float bounds, the neighbourhood gathering and whole candidate sets must be
// identical, not just close, on synthetic clouds and on GPD's krylon cloud.
#include "dome/detect/hand_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/grid_index.hpp"
#include "dome/detect/hand_points.hpp"
#include "dome/detect/local_points.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

// Points on a few spheres and boxes' faces with outward normals, plus a
// table plane: objects a hand can grasp, surfaces that collide.
ProcessedCloud synthetic_cloud(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> p, n;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector3f c(0.15f * u(rng), 0.15f * u(rng), 0.03f + 0.02f * std::fabs(u(rng)));
    const float r = 0.02f + 0.02f * std::fabs(u(rng));
    for (int i = 0; i < 700; ++i) {
      Eigen::Vector3f d(u(rng), u(rng), u(rng));
      if (d.norm() < 1e-3f) continue;
      d.normalize();
      if (d.z() < -0.3f) continue;  // the underside is unseen
      p.push_back(c + r * d), n.push_back(d);
    }
  }
  for (int i = 0; i < 3000; ++i)
    p.emplace_back(0.25f * u(rng), 0.25f * u(rng), 0.f), n.emplace_back(0.f, 0.f, 1.f);
  return make_processed(p, n, {Eigen::Vector3d(0, 0, 1)});
}

ProcessedCloud gpd_krylon() {
  std::ifstream f(test::shared_dir() + "/fixtures/gpd-krylon/krylon_preprocessed_normals.f32",
                  std::ios::binary);
  std::vector<float> raw(3366 * 6);
  f.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4));
  std::vector<Eigen::Vector3f> p, n;
  for (size_t i = 0; i < 3366; ++i)
    p.emplace_back(raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]),
        n.emplace_back(raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]);
  return make_processed(p, n, {Eigen::Vector3d::Zero()});
}

// GPD's search at one sample written with the scalar building blocks: the
// reference the SIMD search must reproduce exactly.
void reference_sample(const ProcessedCloud& cloud, int si, const DetectorConfig& cfg,
                      std::vector<Grasp>& out) {
  const HandGeometry& hand = cfg.hand;
  const Eigen::Vector3f sample = cloud.points[static_cast<size_t>(si)];
  const LocalFrame frame = estimate_local_frame(cloud, sample, cfg.nn_radius);
  const double radius = std::max(
      {hand.hand_outer_diameter - hand.finger_width, hand.hand_depth, hand.hand_height / 2});
  std::vector<int> nbh, slab, inside;
  std::vector<float> d2;
  std::vector<char> free;
  cloud.radius_search(sample, radius, nbh, d2);
  const std::vector<double> angles = hand_angles(cfg.num_orientations);
  const std::vector<double> placements = finger_placements(hand, cfg.num_finger_placements);
  const double aperture = hand.hand_outer_diameter - 2 * hand.finger_width;
  HandPoints pts;
  for (size_t ai = 0; ai < cfg.hand_axes.size(); ++ai) {
    const std::vector<int>* source = &nbh;
    if (cfg.hand_axes[ai] == 2) {
      const Eigen::Vector3f c = frame.curvature_axis().cast<float>();
      const float limit = static_cast<float>(hand.hand_height) + 1e-5f;
      slab.clear();
      for (int i : nbh)
        if (std::fabs(c.dot(cloud.points[static_cast<size_t>(i)] - sample)) < limit)
          slab.push_back(i);
      source = &slab;
    }
    for (size_t k = 0; k < angles.size(); ++k) {
      const Eigen::Matrix3d R = hand_orientation(frame, cfg.hand_axes[ai], angles[k]);
      const Eigen::Matrix3f Rf = R.cast<float>();
      pts.build(cloud, *source, sample, Rf, hand.hand_height);
      double bite = hand.init_bite;
      evaluate_fingers(pts, hand, placements, bite, free);
      std::vector<int> free_idx;
      for (size_t i = 0; i < free.size(); ++i)
        if (free[i]) free_idx.push_back(static_cast<int>(i));
      if (free_idx.empty()) continue;
      const int placement = free_idx[(free_idx.size() - 1) / 2];
      if (cfg.deepen_hand)
        bite = deepest_bite(pts, hand, placements[static_cast<size_t>(placement)], bite,
                            cfg.deepen_step);
      const double center = placements[static_cast<size_t>(placement)] - aperture / 2;
      const double width = closing_region(pts, hand, bite - hand.hand_depth, bite, center, inside);
      if (width < 0) continue;
      Grasp g;
      g.hand.rotation = R;
      g.hand.bottom = bite - hand.hand_depth;
      g.hand.top = bite;
      g.hand.center = center;
      g.width = width;
      g.sample_index = si;
      g.orientation_index = static_cast<int>(ai * angles.size() + k);
      g.finger_placement = placement;
      const AntipodalResult a = antipodal_test(cloud, pts, inside, Rf, AntipodalParams::from(cfg));
      g.left_viable = a.left_viable;
      g.right_viable = a.right_viable;
      out.push_back(g);
    }
  }
}

// Every field bit for bit; returns the number of candidates compared.
size_t expect_same_candidates(const ProcessedCloud& cloud, const DetectorConfig& cfg,
                              int num_samples, int threads) {
  const std::vector<int> samples = draw_samples(cloud.size(), num_samples, 3);
  ThreadPool pool(threads);
  const std::vector<Grasp> fast = gpd_candidates(cloud, samples, cfg, pool);
  std::vector<Grasp> ref;
  for (int s : samples) reference_sample(cloud, s, cfg, ref);
  EXPECT_EQ(fast.size(), ref.size());
  for (size_t i = 0; i < std::min(fast.size(), ref.size()); ++i) {
    const Grasp &a = fast[i], &b = ref[i];
    EXPECT_EQ(a.sample_index, b.sample_index) << i;
    EXPECT_EQ(a.orientation_index, b.orientation_index) << i;
    if (a.sample_index != b.sample_index || a.orientation_index != b.orientation_index) break;
    EXPECT_EQ(a.finger_placement, b.finger_placement) << i;
    EXPECT_EQ(a.hand.top, b.hand.top) << i;
    EXPECT_EQ(a.hand.bottom, b.hand.bottom) << i;
    EXPECT_EQ(a.hand.center, b.hand.center) << i;
    EXPECT_EQ(a.width, b.width) << i;
    EXPECT_EQ(a.left_viable, b.left_viable) << i;
    EXPECT_EQ(a.right_viable, b.right_viable) << i;
    EXPECT_TRUE(a.hand.rotation == b.hand.rotation) << i;
  }
  return fast.size();
}

TEST(HandSearch, FloatBoundsAnswerLikeTheDoubleLimits) {
  std::mt19937 rng(test::test_seed());
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  int mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const double t = i % 3 == 0 ? static_cast<double>(static_cast<float>(u(rng))) : u(rng);
    const float above = float_above(t), below = float_below(t);
    EXPECT_GE(static_cast<double>(above), t);
    EXPECT_LE(static_cast<double>(below), t);
    // Floats at and around the limit.
    float v = std::nextafter(below, -1.f);
    for (int k = 0; k < 4; ++k, v = std::nextafter(v, 1.f)) {
      mismatches += (static_cast<double>(v) < t) != (v < above);
      mismatches += (static_cast<double>(v) > t) != (v > below);
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(HandSearch, GatherEqualsRadiusSearchAndSlab) {
  const ProcessedCloud cloud = synthetic_cloud(test::test_seed());
  std::mt19937 rng(test::test_seed() + 1);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  const GridIndex coarse(cloud.points, 0.0275);
  LocalPoints local;
  std::vector<int> idx, want;
  std::vector<float> d2;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3f q = cloud.points[static_cast<size_t>(rng() % cloud.size())];
    Eigen::Vector3f c(u(rng), u(rng), u(rng));
    if (t % 5 == 0) c = Eigen::Vector3f(1, 0, 0);  // axis-aligned slabs, c.y = c.z = 0
    c.normalize();
    const float r = 0.11f, lim = 0.02f + 1e-5f;
    cloud.radius_search(q, r, idx, d2);
    want.clear();
    for (int i : idx)
      if (t % 7 == 0 || std::fabs(c.dot(cloud.points[static_cast<size_t>(i)] - q)) < lim)
        want.push_back(i);
    gather_local(coarse, q, r, t % 7 == 0 ? nullptr : &c, lim, local);
    std::vector<int> got(local.index.begin(), local.index.begin() + static_cast<long>(local.count));
    for (size_t k = 0; k < local.count; ++k) {
      const Eigen::Vector3f d = cloud.points[static_cast<size_t>(local.index[k])] - q;
      ASSERT_EQ(local.dx[k], d.x());
      ASSERT_EQ(local.dy[k], d.y());
      ASSERT_EQ(local.dz[k], d.z());
    }
    for (size_t k = local.count; k < local.padded(); ++k) EXPECT_TRUE(std::isnan(local.dx[k]));
    std::sort(got.begin(), got.end());
    std::sort(want.begin(), want.end());
    ASSERT_EQ(got, want) << "query " << t;
  }
}

TEST(HandSearch, AntipodalContactsCountLikeAntipodalTest) {
  std::mt19937 rng(test::test_seed());
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int t = 0; t < 500; ++t) {
    const size_t n = 1 + rng() % 200;
    std::vector<float> lateral(n), nl(n);
    for (size_t i = 0; i < n; ++i) lateral[i] = 0.02f * u(rng), nl[i] = u(rng);
    // Values exactly at the limits too.
    lateral[0] = lateral[n / 2] + 0.003f;
    nl[0] = static_cast<float>(std::cos(20 * M_PI / 180));
    std::vector<int> inside(n);
    for (size_t i = 0; i < n; ++i) inside[i] = static_cast<int>(i);
    const auto [lo, hi] = std::minmax_element(lateral.begin(), lateral.end());
    const AntipodalParams p;
    const AntipodalResult a = antipodal_test(lateral, nl, p);
    const AntipodalResult b = antipodal_contacts(lateral.data(), inside, *lo, *hi, p,
                                                 [&](int k) { return nl[static_cast<size_t>(k)]; });
    ASSERT_EQ(a.left_viable, b.left_viable);
    ASSERT_EQ(a.right_viable, b.right_viable);
    ASSERT_EQ(a.left_contacts, b.left_contacts);
    ASSERT_EQ(a.right_contacts, b.right_contacts);
  }
}

TEST(HandSearch, CandidatesIdenticalToScalarSearchOnSyntheticClouds) {
  const ProcessedCloud cloud = synthetic_cloud(test::test_seed());
  DetectorConfig cfg;
  EXPECT_GT(expect_same_candidates(cloud, cfg, 300, 2), 100u);
  DetectorConfig other = cfg;
  other.hand_axes = {0, 1, 2};
  other.deepen_hand = false;
  other.num_finger_placements = 7;
  other.num_orientations = 5;
  other.hand.finger_width = 0.015;
  other.hand.hand_height = 0.03;
  EXPECT_GT(expect_same_candidates(cloud, other, 100, 1), 50u);
}

TEST(HandSearch, CandidatesIdenticalToScalarSearchOnGpdKrylon) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/krylon_preprocessed_normals.f32");
  const ProcessedCloud cloud = gpd_krylon();
  EXPECT_GT(expect_same_candidates(cloud, DetectorConfig(), 500, 2), 1000u);
}

}  // namespace
}  // namespace dome::detect
