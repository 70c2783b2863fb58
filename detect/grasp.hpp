// A detected grasp: GPD's hand frame plus what the detector found out about
// it. Conventions (docs/detect.md has a picture):
//  * rotation columns approach (x, from the hand base toward the object),
//    binormal (y, the closing direction), axis (z = approach x binormal);
//  * position(): GPD's grasp position, the centre of the hand base;
//  * center(): the centre of the closing region (between the fingertips'
//    and the base's depth, midway between the fingers);
//  * width: the extent along the binormal of the points between the fingers.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "dome/encoders/geometry.hpp"

namespace dome::detect {

struct Grasp {
  HandFrame hand;
  double width = 0;
  double score = 0;  // in [0, 1]: a probability for networks, a normalised count for antipodal
  double raw_score =
      0;  // network: logit[1] - logit[0] (GPD's score); antipodal: min viable contacts
  int sample_index = -1;                  // index of the sample in the preprocessed cloud
  int orientation_index = -1;             // gpd: axis * num_orientations + k; qd: 0..195
  int finger_placement = -1;              // gpd only
  int left_viable = 0, right_viable = 0;  // antipodal contacts on each finger side
  std::string pipeline;                   // "gpd" or "qd"
  std::string weights;  // "antipodal" or the weight file (with "(untrained)" if so)

  Eigen::Vector3d position() const { return hand.position(); }
  Eigen::Vector3d center() const {
    return hand.rotation * Eigen::Vector3d((hand.bottom + hand.top) / 2, hand.center, 0) +
           hand.sample;
  }
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(hand.rotation).normalized(); }
  bool antipodal(int min_viable) const {
    return left_viable >= min_viable && right_viable >= min_viable;
  }
};

}  // namespace dome::detect
