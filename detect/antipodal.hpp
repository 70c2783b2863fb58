// The antipodal test (thesis Definition 4.4.1, SPEC section 7): a grasp is
// antipodal if each finger side has at least min_viable contact points whose
// surface normals lie within the friction cone (half angle friction_coeff)
// about the direction opposite to that finger's closing motion, i.e. the
// surface faces the finger. Contacts are the closing-region points within
// extremal_thresh of the region's extreme lateral coordinate on each side
// (the points a closing finger meets first).
//
// Usable as Dome's non-learned classifier and as a labeller of training data:
// the inputs are only hand-frame points and normals.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/hand_points.hpp"

namespace dome::detect {

struct AntipodalResult {
  int left_viable = 0, right_viable = 0;  // contacts inside the cone per side
  int left_contacts = 0, right_contacts = 0;
  bool full(int min_viable) const {
    return left_viable >= min_viable && right_viable >= min_viable;
  }
  bool half(int min_viable) const {
    return left_viable >= min_viable || right_viable >= min_viable;
  }
  // Score in [0, 1]: the mean over the two sides of viable / min_viable,
  // each capped at 1. 1 = antipodal; 0.5 = one side only (common in a single
  // view, where the far side of an object is unseen).
  double score(int min_viable) const;
};

struct AntipodalParams {
  double friction_coeff_deg = 20;
  int min_viable = 6;
  double extremal_thresh = 0.003;
  static AntipodalParams from(const DetectorConfig& c) {
    return {c.friction_coeff, c.min_viable, c.extremal_thresh};
  }
};

// Generic form: lateral coordinates (hand-frame y) of the closing-region
// points and their normals' binormal components (n . binormal).
AntipodalResult antipodal_test(const std::vector<float>& lateral,
                               const std::vector<float>& normal_lateral,
                               const AntipodalParams& params);

// For a hand: `inside` are positions in `pts` (from closing_region), R the
// hand rotation; normals are taken from `cloud`.
AntipodalResult antipodal_test(const ProcessedCloud& cloud, const HandPoints& pts,
                               const std::vector<int>& inside, const Eigen::Matrix3f& R,
                               const AntipodalParams& params);

}  // namespace dome::detect
