// Self-contained encoder tests: reference-twin agreement on a synthetic
// scene, thread-count determinism, bad input, the 4-channel layout.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/synthetic_scene.hpp"
#include "dome/engine/error.hpp"
#include "fixture_util.hpp"
#include "reference_encoders.hpp"

namespace dome::test {
namespace {

struct Scene {
  SyntheticScene s;
  std::vector<HandFrame> frames;
};

const Scene& scene() {
  static const Scene sc = [] {
    Scene x;
    x.s = synthetic_scene(6000, 3, test_seed());
    x.frames = synthetic_frames(x.s, 12, test_seed() + 1);
    return x;
  }();
  return sc;
}

std::vector<cv::Mat> encode(GraspImageKind kind, const EncoderCloud& cloud,
                            const std::vector<HandFrame>& frames, int threads,
                            GraspEncodeStats* stats = nullptr, Tensor* out = nullptr) {
  GraspImageEncoder enc(kind);
  Tensor batch({static_cast<int>(frames.size()), enc.channels(), 60, 60});
  std::vector<cv::Mat> images;
  const GraspEncodeStats st = enc.encode(cloud, frames, batch, threads, &images);
  if (stats) *stats = st;
  if (out) *out = batch;
  return images;
}

// Every channel: at least 99.9 % of pixels equal, none off by more than 1;
// more than min_nonzero non-zero twin pixels (non-trivial images).
void expect_twin_agreement(const std::vector<cv::Mat>& fast, const std::vector<cv::Mat>& twin,
                           size_t min_nonzero) {
  const auto d = diff_channels(fast, twin);
  size_t nonzero = 0;
  for (int ch = 0; ch < static_cast<int>(d.size()); ++ch) {
    SCOPED_TRACE("channel " + std::to_string(ch));
    nonzero += d[ch].nonzero_b;
    EXPECT_GE(d[ch].equal_fraction(), 0.999);
    EXPECT_LE(d[ch].max_abs, 1);
  }
  EXPECT_GT(nonzero, min_nonzero) << "the scene should give non-trivial images";
}

class TwinAgreement : public ::testing::TestWithParam<GraspImageKind> {};

TEST_P(TwinAgreement, FastEncoderMatchesReferenceTwin) {
  SCOPED_TRACE("seed " + std::to_string(test_seed()));
  const GraspImageKind kind = GetParam();
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  GraspEncodeStats stats;
  const auto fast = encode(kind, cloud, sc.frames, 2, &stats);
  reference::Cloud rc{sc.s.points, sc.s.normals};
  std::vector<cv::Mat> twin;
  for (const HandFrame& f : sc.frames) twin.push_back(reference::grasp_image(kind, rc, f));
  expect_twin_agreement(fast, twin, 1000);
  EXPECT_LT(stats.empty_candidates, sc.frames.size());
}

INSTANTIATE_TEST_SUITE_P(AllKinds, TwinAgreement,
                         ::testing::Values(GraspImageKind::Gpd15, GraspImageKind::Gpd12,
                                           GraspImageKind::Gpd3, GraspImageKind::Qd4),
                         [](const auto& info) {
                           return std::string("ch") +
                                  std::to_string(grasp_image_channels(info.param));
                         });

// Other image sizes: below the 8-bit kernels' limit (31) and above it (70,
// the float path), against the reference twin.
TEST(GraspImages, OtherImageSizesMatchReferenceTwin) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  reference::Cloud rc{sc.s.points, sc.s.normals};
  for (int size : {31, 70})
    for (GraspImageKind kind :
         {GraspImageKind::Gpd12, GraspImageKind::Gpd3, GraspImageKind::Gpd15}) {
      SCOPED_TRACE(std::string(grasp_image_kind_name(kind)) + " size " + std::to_string(size));
      ImageGeometry g;
      g.image_size = size;
      const GraspImageEncoder enc(kind, g);
      Tensor batch({static_cast<int>(sc.frames.size()), enc.channels(), size, size});
      std::vector<cv::Mat> fast, twin;
      enc.encode(cloud, sc.frames, batch, 2, &fast);
      for (const HandFrame& f : sc.frames) twin.push_back(reference::grasp_image(kind, rc, f, g));
      expect_twin_agreement(fast, twin, 100);
    }
}

TEST(GraspImages, IdenticalForEveryThreadCount) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  for (GraspImageKind kind : {GraspImageKind::Gpd15, GraspImageKind::Gpd12, GraspImageKind::Gpd3}) {
    Tensor t1, t2, t3;
    encode(kind, cloud, sc.frames, 1, nullptr, &t1);
    encode(kind, cloud, sc.frames, 2, nullptr, &t2);
    encode(kind, cloud, sc.frames, 3, nullptr, &t3);
    ASSERT_EQ(t1.size(), t2.size());
    EXPECT_EQ(0, std::memcmp(t1.data(), t2.data(), t1.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(t1.data(), t3.data(), t1.size() * sizeof(float)));
  }
}

// 15ch hand sets: candidates with the same sample, one after another, share
// the neighbourhood and its centroid (one task per hand set). Their images
// are the images of each candidate encoded on its own.
TEST(GraspImages, HandSetsGiveTheImagesOfSingleCandidates) {
  // A hand set's candidates share their neighbourhood and occluded voxels
  // (marked once for all of them); each image must be the one the candidate
  // gets alone. The first candidate of each set is moved 8 cm back along its
  // approach axis (an empty closing region: the set's voxels are then marked
  // by a later candidate), and the first set has a candidate a metre away
  // (too far to share: each candidate of that set marks its own).
  const Scene& sc = scene();
  for (int cameras : {1, 2}) {
    SCOPED_TRACE(std::to_string(cameras) + " camera(s)");
    std::vector<Eigen::Vector3d> cams = {Eigen::Vector3d::Zero()};
    if (cameras == 2) cams.push_back(Eigen::Vector3d(0.5, -0.3, 0.4));
    EncoderCloud cloud(sc.s.points, sc.s.normals, cams);
    std::vector<HandFrame> sets;
    std::vector<size_t> firsts;
    for (size_t i = 0; i < sc.frames.size(); ++i) {
      const HandFrame& f = sc.frames[i];
      firsts.push_back(sets.size());
      HandFrame back = f;
      back.bottom = f.bottom - 0.08;
      back.top = f.top - 0.08;
      sets.push_back(back);
      for (int k = 0; k < 4; ++k) {  // GPD's rotations about the hand axis
        HandFrame g = f;
        g.rotation = f.rotation * Eigen::AngleAxisd(0.4 * k, Eigen::Vector3d::UnitZ());
        g.bottom = f.bottom - 0.005 * k;
        g.top = f.top - 0.005 * k;
        sets.push_back(g);
      }
      if (i == 0) {
        HandFrame far = f;
        far.bottom = f.bottom - 1.0;
        far.top = f.top - 1.0;
        sets.push_back(far);
      }
    }
    Tensor together;
    GraspEncodeStats st;
    encode(GraspImageKind::Gpd15, cloud, sets, 2, &st, &together);
    EXPECT_GT(st.occlusion_points, 0u);
    size_t empty_first = 0;
    for (size_t f : firsts) empty_first += st.empty[f];
    EXPECT_GT(empty_first, 0u) << "no set starts with an empty candidate: the test misses a case";
    for (size_t n = 0; n < sets.size(); ++n) {
      Tensor alone;
      encode(GraspImageKind::Gpd15, cloud, {sets[n]}, 1, nullptr, &alone);
      ASSERT_EQ(alone.size() * sets.size(), together.size());
      EXPECT_EQ(0, std::memcmp(alone.data(), together.item(static_cast<int>(n)),
                               alone.size() * sizeof(float)))
          << "candidate " << n;
    }
  }
}

TEST(GraspImages, FourChannelIsProjectionZeroOfTwelve) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  const auto c12 = encode(GraspImageKind::Gpd12, cloud, sc.frames, 1);
  const auto c4 = encode(GraspImageKind::Qd4, cloud, sc.frames, 1);
  const auto c3 = encode(GraspImageKind::Gpd3, cloud, sc.frames, 1);
  for (size_t n = 0; n < c12.size(); ++n) {
    std::vector<cv::Mat> p12, p4, p3;
    cv::split(c12[n], p12);
    cv::split(c4[n], p4);
    cv::split(c3[n], p3);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(cv::countNonZero(p12[k] != p4[k]), 0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(cv::countNonZero(p12[k] != p3[k]), 0);
  }
}

TEST(GraspImages, ValuesAreIntegers0To255) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  Tensor t;
  encode(GraspImageKind::Gpd15, cloud, sc.frames, 1, nullptr, &t);
  float hi = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    ASSERT_EQ(t[i], std::round(t[i]));
    ASSERT_GE(t[i], 0.f);
    ASSERT_LE(t[i], 255.f);
    hi = std::max(hi, t[i]);
  }
  EXPECT_EQ(hi, 255.f);
}

TEST(GraspImages, BadPointsAreSkippedAndCounted) {
  const Scene& sc = scene();
  Eigen::Matrix3Xf p = sc.s.points, n = sc.s.normals;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  p(0, 0) = nan;
  p(1, 1) = inf;
  n(2, 2) = nan;
  n.col(3).setZero();
  n.col(4).setZero();
  EncoderCloud bad(p, n);
  EXPECT_EQ(bad.stats().input_points, static_cast<size_t>(p.cols()));
  EXPECT_EQ(bad.stats().nonfinite_points, 3u);
  EXPECT_EQ(bad.stats().zero_normals, 2u);
  EXPECT_EQ(bad.stats().used_points, static_cast<size_t>(p.cols()) - 5);
  // The images equal those of the cloud without these five points.
  Eigen::Matrix3Xf p2 = p.rightCols(p.cols() - 5), n2 = n.rightCols(n.cols() - 5);
  EncoderCloud good(p2, n2);
  for (GraspImageKind kind : {GraspImageKind::Gpd15, GraspImageKind::Gpd3}) {
    Tensor a, b;
    encode(kind, bad, sc.frames, 1, nullptr, &a);
    encode(kind, good, sc.frames, 1, nullptr, &b);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
  }
}

// The encoders keep only each cell's winning key, whose low 32 bits are the
// winner's input index, and find the point from it: the inverse must hold
// with skipped points and merged duplicates too.
TEST(GraspImages, PointOfInputInvertsInputIndex) {
  const Scene& sc = scene();
  const int n0 = static_cast<int>(sc.s.points.cols());
  Eigen::Matrix3Xf p(3, n0 + 40), n(3, n0 + 40);
  p.leftCols(n0) = sc.s.points;
  n.leftCols(n0) = sc.s.normals;
  for (int i = 0; i < 40; ++i) {  // exact duplicates of scattered points
    p.col(n0 + i) = sc.s.points.col((i * 131) % n0);
    n.col(n0 + i) = sc.s.normals.col((i * 131) % n0);
  }
  p(0, 5) = std::numeric_limits<float>::quiet_NaN();
  n.col(7).setZero();
  const EncoderCloud cloud(p, n);
  ASSERT_LT(cloud.size(), static_cast<size_t>(p.cols()));
  std::vector<uint8_t> seen(p.cols(), 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const uint32_t in = cloud.input_index()[i];
    ASSERT_LT(in, static_cast<uint32_t>(p.cols()));
    EXPECT_EQ(seen[in]++, 0) << "input index " << in << " twice";
    EXPECT_EQ(cloud.point_of_input()[in], i);
  }
}

TEST(GraspImages, CandidateWithoutPointsGivesFlaggedZeroImage) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  std::vector<HandFrame> frames = {sc.frames[0], sc.frames[1]};
  frames[1].sample = Eigen::Vector3d(5, 5, 5);  // nothing near
  GraspEncodeStats stats;
  Tensor t;
  encode(GraspImageKind::Gpd15, cloud, frames, 1, &stats, &t);
  EXPECT_EQ(stats.empty_candidates, 1u);
  EXPECT_EQ(stats.empty[0], 0);
  EXPECT_EQ(stats.empty[1], 1);
  const float* item = t.item(1);
  for (size_t i = 0; i < t.item_size(); ++i) ASSERT_EQ(item[i], 0.f);
  float first = 0;
  for (size_t i = 0; i < t.item_size(); ++i) first = std::max(first, t.item(0)[i]);
  EXPECT_GT(first, 0.f);
}

TEST(GraspImages, BadFramesGeometryAndShapesAreErrors) {
  const Scene& sc = scene();
  EncoderCloud cloud(sc.s.points, sc.s.normals);
  GraspImageEncoder enc(GraspImageKind::Gpd12);
  std::vector<HandFrame> frames = {sc.frames[0]};
  Tensor ok({1, 12, 60, 60});
  EXPECT_NO_THROW(enc.encode(cloud, frames, ok, 1));
  Tensor wrong({1, 15, 60, 60});
  EXPECT_THROW(enc.encode(cloud, frames, wrong, 1), Error);
  Tensor wrong_n({2, 12, 60, 60});
  EXPECT_THROW(enc.encode(cloud, frames, wrong_n, 1), Error);
  frames[0].rotation(0, 0) += 0.1;  // not orthonormal
  EXPECT_THROW(enc.encode(cloud, frames, ok, 1), Error);
  frames = {sc.frames[0]};
  frames[0].rotation.col(2) *= -1;  // left-handed
  EXPECT_THROW(enc.encode(cloud, frames, ok, 1), Error);
  ImageGeometry g;
  g.volume_width = 0;
  EXPECT_THROW(GraspImageEncoder(GraspImageKind::Gpd15, g), Error);
  g = ImageGeometry();
  g.volume_height = -0.02;
  EXPECT_THROW(GraspImageEncoder(GraspImageKind::Gpd3, g), Error);
  HandGeometry h;
  h.hand_depth = 0;
  EXPECT_THROW(GraspImageEncoder(GraspImageKind::Gpd3, ImageGeometry(), h), Error);
  EXPECT_THROW(grasp_image_kind_from_channels(5), Error);
  EXPECT_THROW(enc.encode(cloud, {sc.frames[0]}, ok, 0), Error);
}

TEST(GraspImages, TwoCamerasOccludeTheIntersection) {
  // With a second camera seeing every point from the opposite side, the
  // occluded set is the intersection of the two: never more than one camera's.
  const Scene& sc = scene();
  EncoderCloud one(sc.s.points, sc.s.normals, {Eigen::Vector3d::Zero()});
  EncoderCloud two(sc.s.points, sc.s.normals,
                   {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.2)});
  GraspEncodeStats s1, s2;
  encode(GraspImageKind::Gpd15, one, sc.frames, 1, &s1);
  const auto i2 = encode(GraspImageKind::Gpd15, two, sc.frames, 1, &s2);
  EXPECT_LT(s2.occlusion_points, s1.occlusion_points);
  reference::Cloud rc{
      sc.s.points, sc.s.normals, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.2)}};
  std::vector<cv::Mat> twin;
  for (int k = 0; k < 4; ++k)
    twin.push_back(reference::grasp_image(GraspImageKind::Gpd15, rc, sc.frames[k]));
  std::vector<cv::Mat> head(i2.begin(), i2.begin() + 4);
  const auto d = diff_channels(head, twin);
  for (int ch : {4, 9, 14}) {
    EXPECT_GE(d[ch].equal_fraction(), 0.999);
    EXPECT_LE(d[ch].max_abs, 1);
  }
}

}  // namespace
}  // namespace dome::test
