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

// The same counts as antipodal_test(lateral, normal_lateral) for the
// closing-region points lateral[inside[i]], whose minimum and maximum lo / hi
// are known (points_in_box, detect/hand_search.hpp), with the normal's
// lateral component normal_lateral(k) computed only for the contacts (k is
// the position in `lateral`). Comparisons in float with bounds equivalent to
// antipodal_test's double ones, so the counts are identical.
template <typename NormalLateral>
AntipodalResult antipodal_contacts(const float* lateral, const std::vector<int>& inside, float lo,
                                   float hi, const AntipodalParams& params,
                                   NormalLateral&& normal_lateral);

// For a hand: `inside` are positions in `pts` (from closing_region), R the
// hand rotation; normals are taken from `cloud`.
AntipodalResult antipodal_test(const ProcessedCloud& cloud, const HandPoints& pts,
                               const std::vector<int>& inside, const Eigen::Matrix3f& R,
                               const AntipodalParams& params);

// The float limits of antipodal_contacts: y < lo + thresh, y > hi - thresh,
// -ny > cos(cone) and ny > cos(cone) as float comparisons.
struct AntipodalFloatLimits {
  float left, right, cone;
  AntipodalFloatLimits(float lo, float hi, const AntipodalParams& params);
};

template <typename NormalLateral>
AntipodalResult antipodal_contacts(const float* lateral, const std::vector<int>& inside, float lo,
                                   float hi, const AntipodalParams& params,
                                   NormalLateral&& normal_lateral) {
  AntipodalResult r;
  if (inside.empty()) return r;
  const AntipodalFloatLimits lim(lo, hi, params);
  for (int k : inside) {
    const float y = lateral[static_cast<size_t>(k)];
    const bool left = y<lim.left, right = y> lim.right;
    if (!left && !right) continue;
    const float ny = normal_lateral(k);
    if (left) ++r.left_contacts, r.left_viable += -ny > lim.cone;
    if (right) ++r.right_contacts, r.right_viable += ny > lim.cone;
  }
  return r;
}

}  // namespace dome::detect
