// Hand and image geometry with GPD's parameter names and defaults (SPEC
// sections 2-3), and a grasp candidate's hand frame. Shared by the encoders,
// the candidate generators and the detector.
#pragma once

#include <Eigen/Core>
#include <string>

namespace dome {

struct HandGeometry {
  double finger_width = 0.01;
  double hand_outer_diameter = 0.12;  // max aperture + 2 finger widths
  double hand_depth = 0.06;           // finger length
  double hand_height = 0.02;
  double init_bite = 0.01;
  void validate() const;  // throws dome::Error for non-positive sizes
};

struct ImageGeometry {
  double volume_width = 0.10;   // along the closing direction (binormal)
  double volume_depth = 0.06;   // along the approach, from the closing region's bottom
  double volume_height = 0.02;  // half height along the hand axis (cuboid spans +-height)
  int image_size = 60;
  int num_channels = 15;
  void validate() const;  // throws dome::Error for non-positive sizes
};

// A grasp candidate's hand pose, GPD's convention. rotation columns:
// approach (x, from the hand base toward the object), binormal (y, closing
// direction), axis (z). bottom/top: extent of the closing region along the
// approach, center: its centre along the binormal, all in hand-frame metres
// relative to `sample`. GPD's grasp position (hand base centre) is
// rotation * (bottom, center, 0) + sample.
struct HandFrame {
  Eigen::Vector3d sample = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double bottom = 0, top = 0, center = 0;

  Eigen::Vector3d approach() const { return rotation.col(0); }
  Eigen::Vector3d binormal() const { return rotation.col(1); }
  Eigen::Vector3d axis() const { return rotation.col(2); }
  Eigen::Vector3d position() const {
    return rotation * Eigen::Vector3d(bottom, center, 0) + sample;
  }
  // Throws dome::Error unless the rotation is orthonormal and right-handed.
  void validate(double tolerance = 1e-4) const;
};

}  // namespace dome
