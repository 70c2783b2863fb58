// Dome's grasp images against the images GPD made for the krylon fixture.
#include <gtest/gtest.h>

#include "dome/encoders/grasp_image.hpp"
#include "fixture_util.hpp"
#include "reference_encoders.hpp"

namespace dome::test {
namespace {

struct Encoded {
  std::vector<cv::Mat> images;
  GraspEncodeStats stats;
};

Encoded encode_krylon(GraspImageKind kind, int threads = 1) {
  Eigen::Matrix3Xf points, normals;
  load_krylon_cloud(points, normals);
  EncoderCloud cloud(points, normals, {Eigen::Vector3d::Zero()});
  const std::vector<HandFrame> frames = read_frames_json(krylon("frames.json"));
  GraspImageEncoder enc(kind);
  Tensor batch({static_cast<int>(frames.size()), enc.channels(), 60, 60});
  Encoded e;
  e.stats = enc.encode(cloud, frames, batch, threads, &e.images);
  return e;
}

void expect_exact_channels(const std::vector<ChannelDiff>& d, const std::vector<int>& channels,
                           const char* what) {
  for (int ch : channels) {
    SCOPED_TRACE(std::string(what) + " channel " + std::to_string(ch));
    std::cout << what << " ch " << ch << ": equal " << d[ch].equal_fraction() * 100
              << "%, off by 1 " << d[ch].off_by_one << ", worse " << d[ch].worse << ", max "
              << d[ch].max_abs << "\n";
    EXPECT_GE(d[ch].equal_fraction(), 0.99);
    EXPECT_LE(d[ch].max_abs, 1);
  }
}

TEST(GpdFixture, ThreeChannelMatchesGpd) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/images_3ch.u8");
  const Encoded e = encode_krylon(GraspImageKind::Gpd3);
  EXPECT_EQ(e.stats.empty_candidates, 0u);
  std::cout << "points in cuboids " << e.stats.points_in_cuboids << "\n";
  write_gpd_images(data_dir() + "/dome_krylon_3ch.u8", e.images);
  const auto gpd = read_gpd_images(krylon("images_3ch.u8"), 3);
  ASSERT_EQ(gpd.size(), e.images.size());
  expect_exact_channels(diff_channels(e.images, gpd), {0, 1, 2}, "3ch");
}

TEST(GpdFixture, TwelveChannelMatchesGpd) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/images_12ch.u8");
  const Encoded e = encode_krylon(GraspImageKind::Gpd12);
  const auto gpd = read_gpd_images(krylon("images_12ch.u8"), 12);
  ASSERT_EQ(gpd.size(), e.images.size());
  expect_exact_channels(diff_channels(e.images, gpd), {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11},
                        "12ch");
}

TEST(GpdFixture, FifteenChannelMatchesGpd) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/images_15ch_run2.u8");
  const Encoded e = encode_krylon(GraspImageKind::Gpd15);
  const auto run1 = read_gpd_images(krylon("images_15ch.u8"), 15);
  const auto run2 = read_gpd_images(krylon("images_15ch_run2.u8"), 15);
  ASSERT_EQ(run1.size(), e.images.size());
  const auto d1 = diff_channels(e.images, run1);
  expect_exact_channels(d1, {0, 1, 2, 3, 5, 6, 7, 8, 10, 11, 12, 13}, "15ch");
  // Occlusion channels: compared statistically with GPD's own run-to-run spread.
  const auto gpd_spread = diff_channels(run1, run2);
  const auto d2 = diff_channels(e.images, run2);
  for (int ch : {4, 9, 14}) {
    SCOPED_TRACE("occlusion channel " + std::to_string(ch));
    std::cout << "15ch occlusion ch " << ch << ": mean |dome - run1| " << d1[ch].mean_abs()
              << ", |dome - run2| " << d2[ch].mean_abs() << ", |run1 - run2| "
              << gpd_spread[ch].mean_abs() << "; non-zero mismatch dome/run1 "
              << d1[ch].nonzero_mismatch_fraction() * 100 << "%, run1/run2 "
              << gpd_spread[ch].nonzero_mismatch_fraction() * 100 << "%; non-zero dome "
              << double(d1[ch].nonzero_a) / d1[ch].pixels << " gpd "
              << double(d1[ch].nonzero_b) / d1[ch].pixels << "\n";
    EXPECT_LE(d1[ch].mean_abs(), gpd_spread[ch].mean_abs());
    EXPECT_LE(d2[ch].mean_abs(), gpd_spread[ch].mean_abs());
    EXPECT_LE(d1[ch].nonzero_mismatch_fraction(), gpd_spread[ch].nonzero_mismatch_fraction());
    EXPECT_LE(d2[ch].nonzero_mismatch_fraction(), gpd_spread[ch].nonzero_mismatch_fraction());
  }
}

}  // namespace
}  // namespace dome::test

namespace dome::test {
namespace {

TEST(GpdFixture, ReferenceTwinMatchesGpdAndFastEncoder) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/images_15ch.u8");
  Eigen::Matrix3Xf points, normals;
  load_krylon_cloud(points, normals);
  const std::vector<HandFrame> frames = read_frames_json(krylon("frames.json"));
  const auto gpd = read_gpd_images(krylon("images_15ch.u8"), 15);
  const Encoded fast = encode_krylon(GraspImageKind::Gpd15);
  reference::Cloud rc{points, normals};
  std::vector<cv::Mat> twin, g, f;
  for (int n = 0; n < 64; n += 9) {  // a few: the twin is slow
    twin.push_back(reference::grasp_image(GraspImageKind::Gpd15, rc, frames[n]));
    g.push_back(gpd[n]);
    f.push_back(fast.images[n]);
  }
  const auto dg = diff_channels(twin, g);
  const auto df = diff_channels(twin, f);
  for (int ch = 0; ch < 15; ++ch) {
    SCOPED_TRACE("channel " + std::to_string(ch));
    EXPECT_GE(df[ch].equal_fraction(), 0.999);
    EXPECT_LE(df[ch].max_abs, 1);
    if (ch % 5 == 4) continue;  // occlusion: GPD's is random
    EXPECT_GE(dg[ch].equal_fraction(), 0.99);
    EXPECT_LE(dg[ch].max_abs, 1);
  }
}

TEST(GpdFixture, EncodeCommandWritesGpdImages) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/krylon_preprocessed_normals.pcd");
  const std::string out = data_dir() + "/cli_krylon_12ch.u8",
                    png = data_dir() + "/cli_krylon_12ch.png";
  const std::string cmd = cli() + " encode --cloud " + krylon("krylon_preprocessed_normals.pcd") +
                          " --frames " + krylon("frames.json") + " --channels 12 --out " + out +
                          " --png " + png + " --threads 2 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto ours = read_gpd_images(out, 12), gpd = read_gpd_images(krylon("images_12ch.u8"), 12);
  ASSERT_EQ(ours.size(), gpd.size());
  for (const auto& d : diff_channels(ours, gpd)) {
    EXPECT_GE(d.equal_fraction(), 0.99);
    EXPECT_LE(d.max_abs, 1);
  }
  EXPECT_TRUE(file_exists(png));
}

}  // namespace
}  // namespace dome::test
