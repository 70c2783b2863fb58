// More jitter realizations than one voxel hash serves (six per hash, see
// encoders/occlusion.cpp): the fast encoder still agrees with the reference
// twin, which follows occlusion_jitter literally.
#include <gtest/gtest.h>

#include <set>

#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/synthetic_scene.hpp"
#include "fixture_util.hpp"
#include "reference_encoders.hpp"

namespace dome::test {
namespace {

TEST(OcclusionRealizations, SevenRealizationsMatchTheTwin) {
  SCOPED_TRACE("seed " + std::to_string(test_seed()));
  const SyntheticScene s = synthetic_scene(6000, 3, test_seed() + 7);
  const std::vector<HandFrame> frames = synthetic_frames(s, 4, test_seed() + 8);
  OcclusionParams occ;
  occ.realizations = 7;
  const GraspImageEncoder enc(GraspImageKind::Gpd15, {}, {}, occ);
  EncoderCloud cloud(s.points, s.normals);
  Tensor batch({static_cast<int>(frames.size()), 15, 60, 60});
  std::vector<cv::Mat> fast;
  enc.encode(cloud, frames, batch, 2, &fast);
  reference::Cloud rc{s.points, s.normals};
  std::vector<cv::Mat> twin;
  for (const HandFrame& f : frames)
    twin.push_back(reference::grasp_image(GraspImageKind::Gpd15, rc, f, {}, {}, occ));
  const auto d = diff_channels(fast, twin);
  size_t nonzero = 0;
  for (int ch : {4, 9, 14}) {
    SCOPED_TRACE("channel " + std::to_string(ch));
    nonzero += d[ch].nonzero_b;
    EXPECT_GE(d[ch].equal_fraction(), 0.999);
    EXPECT_LE(d[ch].max_abs, 1);
  }
  EXPECT_GT(nonzero, 500u) << "the scene should give non-trivial occlusion images";
}

TEST(OcclusionRealizations, HashBitsGiveDifferentShifts) {
  // The six realizations of one hash use disjoint bits: over many voxels
  // they are not copies of each other, nor of the next hash's (independent
  // picks from 64 quantiles agree for about 1 voxel in 64).
  for (int r = 0; r < 7; ++r)
    for (int q = r + 1; q < 8; ++q) {
      int same = 0;
      for (int v = 0; v < 640; ++v)
        same +=
            occlusion_jitter(v, 3 * v - 7, 11 - v, r) == occlusion_jitter(v, 3 * v - 7, 11 - v, q);
      EXPECT_LT(same, 30) << "realizations " << r << " and " << q;
    }
  std::set<double> values;
  for (int v = 0; v < 2000; ++v) values.insert(occlusion_jitter(v, 0, 0, 0));
  EXPECT_EQ(values.size(), 64u) << "the hash picks every entry of the quantile table";
}

}  // namespace
}  // namespace dome::test
