// GraspImageEncoder::region_box: an encoder cloud holding only the points in
// the frames' region boxes gives the same images, bit for bit, as the whole
// cloud (the detector builds its encoder cloud that way).
#include <gtest/gtest.h>

#include <cstring>

#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/synthetic_scene.hpp"

namespace dome {
namespace {

bool in_box(const Eigen::Vector3f& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= lo[k] && p[k] <= hi[k])) return false;
  return true;
}

// The points inside any of the frames' boxes, in cloud order.
void subset(const SyntheticScene& s, const GraspImageEncoder& enc,
            const std::vector<HandFrame>& frames, Eigen::Matrix3Xf& pts, Eigen::Matrix3Xf& nrm) {
  std::vector<Eigen::Vector3d> lo(frames.size()), hi(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) enc.region_box(frames[f], lo[f], hi[f]);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < s.points.cols(); ++i)
    for (size_t f = 0; f < frames.size(); ++f)
      if (in_box(s.points.col(i), lo[f], hi[f])) {
        keep.push_back(i);
        break;
      }
  pts.resize(3, static_cast<Eigen::Index>(keep.size()));
  nrm.resize(3, static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) {
    pts.col(static_cast<Eigen::Index>(k)) = s.points.col(keep[k]);
    nrm.col(static_cast<Eigen::Index>(k)) = s.normals.col(keep[k]);
  }
}

TEST(GraspImageRegion, SubsetCloudGivesIdenticalImages) {
  const SyntheticScene scene = synthetic_scene(40000, 5, 3);
  const EncoderCloud full(scene.points, scene.normals);
  for (GraspImageKind kind :
       {GraspImageKind::Gpd15, GraspImageKind::Gpd12, GraspImageKind::Gpd3, GraspImageKind::Qd4}) {
    const GraspImageEncoder enc(kind);
    // One frame alone (its own box only) and a few together.
    for (int count : {1, 6}) {
      const std::vector<HandFrame> frames = synthetic_frames(scene, count, 11 + count);
      Eigen::Matrix3Xf pts, nrm;
      subset(scene, enc, frames, pts, nrm);
      ASSERT_GT(pts.cols(), 0);
      ASSERT_LT(pts.cols(), scene.points.cols()) << "the boxes should not cover the scene";
      const EncoderCloud part(pts, nrm);
      Tensor a({count, enc.channels(), 60, 60}), b(a.shape());
      const GraspEncodeStats sa = enc.encode(full, frames, a);
      const GraspEncodeStats sb = enc.encode(part, frames, b);
      EXPECT_EQ(sa.empty, sb.empty);
      EXPECT_EQ(0, std::memcmp(a.data(), b.data(), sizeof(float) * a.size()))
          << grasp_image_kind_name(kind) << ", " << count << " frames";
    }
  }
}

TEST(GraspImageRegion, BoxHoldsTheCuboid) {
  const GraspImageEncoder enc(GraspImageKind::Gpd3);
  HandFrame f;
  f.sample = Eigen::Vector3d(0.1, -0.2, 0.5);
  f.bottom = -0.02;
  f.top = 0.04;
  f.center = 0.01;
  Eigen::Vector3d lo, hi;
  enc.region_box(f, lo, hi);
  // Identity rotation: the cuboid is bottom..bottom+depth, center+-width/2, +-height.
  const ImageGeometry& g = enc.image_geometry();
  EXPECT_LE(lo.x(), f.sample.x() + f.bottom);
  EXPECT_GE(hi.x(), f.sample.x() + f.bottom + g.volume_depth);
  EXPECT_LE(lo.y(), f.sample.y() + f.center - g.volume_width / 2);
  EXPECT_GE(hi.y(), f.sample.y() + f.center + g.volume_width / 2);
  EXPECT_LE(lo.z(), f.sample.z() - g.volume_height);
  EXPECT_GE(hi.z(), f.sample.z() + g.volume_height);
  // ...and not much more (a few millimetres of margin).
  EXPECT_LT(hi.x() - lo.x(), g.volume_depth + 0.01);
}

}  // namespace
}  // namespace dome
