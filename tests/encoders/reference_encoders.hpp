// Reference twins of the encoders, for tests only: they follow the
// definitions literally (brute-force neighbourhood sorted like PCL's radius
// search, a full S^3 voxel grid of point lists, GPD's running formulas in
// neighbourhood order, OpenCV's dilate/normalize/convertTo), slowly.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "dome/encoders/geometry.hpp"
#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/proposal_maps.hpp"

namespace dome::reference {

struct Cloud {
  Eigen::Matrix3Xf points, normals;
  std::vector<Eigen::Vector3d> cameras = {Eigen::Vector3d::Zero()};
  std::vector<uint32_t> masks;  // empty: every camera sees every point
};

// One candidate's GPD-style image (CV_8UC(channels)); all zero if no point
// lies in the closing region.
cv::Mat grasp_image(GraspImageKind kind, const Cloud& cloud, const HandFrame& frame,
                    const ImageGeometry& image = {}, const HandGeometry& hand = {},
                    const OcclusionParams& occlusion = {});

// The proposal net's crops for one sample: {3, c, c} floats, row-major per
// view, from maps built point by point; false if the sample is outside.
bool proposal_crop(const ProposalEncoderParams& params, const Eigen::Matrix3Xf& points,
                   const Eigen::Vector3d& sample, std::vector<float>& out);

}  // namespace dome::reference
