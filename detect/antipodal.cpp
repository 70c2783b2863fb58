#include "dome/detect/antipodal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dome/detect/hand_search.hpp"

namespace dome::detect {

double AntipodalResult::score(int min_viable) const {
  const double m = std::max(1, min_viable);
  return 0.5 * (std::min(1.0, left_viable / m) + std::min(1.0, right_viable / m));
}

AntipodalResult antipodal_test(const std::vector<float>& lateral,
                               const std::vector<float>& normal_lateral,
                               const AntipodalParams& params) {
  AntipodalResult r;
  if (lateral.empty()) return r;
  const auto [lo_it, hi_it] = std::minmax_element(lateral.begin(), lateral.end());
  const double lo = *lo_it, hi = *hi_it;
  const double cos_cone = std::cos(params.friction_coeff_deg * M_PI / 180.0);
  for (size_t i = 0; i < lateral.size(); ++i) {
    const double y = lateral[i], ny = normal_lateral[i];
    // The left finger (at low y) closes toward +y: the surface it meets must
    // face -y; the right finger's must face +y.
    if (y < lo + params.extremal_thresh) {
      ++r.left_contacts;
      if (-ny > cos_cone) ++r.left_viable;
    }
    if (y > hi - params.extremal_thresh) {
      ++r.right_contacts;
      if (ny > cos_cone) ++r.right_viable;
    }
  }
  return r;
}

AntipodalFloatLimits::AntipodalFloatLimits(float lo, float hi, const AntipodalParams& params) {
  // antipodal_test compares the float values, widened to double, with these
  // double limits; float_above / float_below give the same answers in float.
  left = float_above(static_cast<double>(lo) + params.extremal_thresh);
  right = float_below(static_cast<double>(hi) - params.extremal_thresh);
  cone = float_below(std::cos(params.friction_coeff_deg * M_PI / 180.0));
}

AntipodalResult antipodal_test(const ProcessedCloud& cloud, const HandPoints& pts,
                               const std::vector<int>& inside, const Eigen::Matrix3f& R,
                               const AntipodalParams& params) {
  thread_local std::vector<float> lateral, nlat;
  lateral.clear();
  nlat.clear();
  const Eigen::Vector3f b = R.col(1);
  for (int k : inside) {
    lateral.push_back(pts.y[static_cast<size_t>(k)]);
    nlat.push_back(cloud.normals[static_cast<size_t>(pts.index[static_cast<size_t>(k)])].dot(b));
  }
  return antipodal_test(lateral, nlat, params);
}

}  // namespace dome::detect
