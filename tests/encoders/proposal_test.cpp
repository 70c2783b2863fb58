// The proposal net's three-view height maps and crops.
#include <gtest/gtest.h>

#include "dome/encoders/proposal_maps.hpp"
#include "dome/encoders/synthetic_scene.hpp"
#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"
#include "reference_encoders.hpp"
#include "test_util.hpp"

namespace dome::test {
namespace {

TEST(ProposalCrops, MatchReferenceTwin) {
  const SyntheticScene s = synthetic_scene(8000, 3, test_seed());
  ProposalEncoderParams prm;
  prm.point_of_interest = Eigen::Vector3d(0, 0, 0.55);
  ThreeViewMaps maps(prm, s.points);
  std::vector<Eigen::Vector3d> samples;
  for (int i = 0; i < 20; ++i) samples.push_back(s.points.col(i * 37).cast<double>());
  samples.push_back(Eigen::Vector3d(3, 0, 0.5));                    // outside the cube
  samples.push_back(Eigen::Vector3d(0.199, -0.199, 0.55 + 0.199));  // at a corner: partial crops
  Tensor batch({static_cast<int>(samples.size()), 3, 60, 60});
  const CropStats st = maps.crop(samples, batch, 2);
  EXPECT_GE(st.outside, 1u);
  EXPECT_LT(st.outside, samples.size() / 2);
  EXPECT_EQ(st.flags[20], 1);
  double total = 0;
  for (size_t n = 0; n < samples.size(); ++n) {
    std::vector<float> ref;
    const bool inside = reference::proposal_crop(prm, s.points, samples[n], ref);
    EXPECT_EQ(inside, st.flags[n] == 0);
    for (size_t i = 0; i < ref.size(); ++i) {
      ASSERT_EQ(batch.item(static_cast<int>(n))[i], ref[i]) << "sample " << n << " value " << i;
      total += ref[i];
    }
  }
  EXPECT_GT(total, 0);
}

TEST(ProposalCrops, SameForEveryThreadCount) {
  const SyntheticScene s = synthetic_scene(5000, 2, test_seed());
  ProposalEncoderParams prm;
  prm.point_of_interest = Eigen::Vector3d(0, 0, 0.55);
  EncoderCloud cloud(s.points, s.normals);
  ThreeViewMaps maps(prm, cloud);
  std::vector<Eigen::Vector3d> samples;
  for (int i = 0; i < 50; ++i) samples.push_back(s.points.col(i * 11).cast<double>());
  Tensor a({50, 3, 60, 60}), b({50, 3, 60, 60});
  maps.crop(samples, a, 1);
  maps.crop(samples, b, 2);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
  Tensor wrong({50, 3, 60, 59});
  EXPECT_THROW(maps.crop(samples, wrong, 1), Error);
}

TEST(ProposalCrops, ParametersRoundTripAndAreCheckedOnLoad) {
  ProposalEncoderParams prm;
  prm.cube_extent = 0.3;
  prm.metres_per_pixel = 0.003;
  prm.point_of_interest = Eigen::Vector3d(0.1, -0.05, 0.7);
  EXPECT_TRUE(ProposalEncoderParams::from_json(prm.to_json()) == prm);
  // Through a weight file's metadata, written and read back.
  WeightFile w = random_weights(models::by_name("psn-196"), 3);
  record_proposal_encoder(w.metadata, prm);
  const std::string path = data_dir() + "/psn_with_encoder.dome";
  w.write(path, DType::F32);
  const WeightFile r = WeightFile::read(path);
  EXPECT_NO_THROW(check_proposal_encoder(r.metadata, prm));
  ProposalEncoderParams other = prm;
  other.metres_per_pixel = 0.0025;
  EXPECT_THROW(check_proposal_encoder(r.metadata, other), Error);
  other = prm;
  other.point_of_interest.z() = 0.5;
  EXPECT_THROW(check_proposal_encoder(r.metadata, other), Error);
  EXPECT_THROW(check_proposal_encoder(nlohmann::json::object(), prm), Error);
  ProposalEncoderParams bad = prm;
  bad.metres_per_pixel = 0.0031;  // extent / mpp not an integer
  EXPECT_THROW(bad.validate(), Error);
  EXPECT_THROW(ThreeViewMaps(bad, Eigen::Matrix3Xf(3, 0)), Error);
}

}  // namespace
}  // namespace dome::test
