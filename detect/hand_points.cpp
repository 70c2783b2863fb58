#include "dome/detect/hand_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dome::detect {

void HandPoints::build(const ProcessedCloud& cloud, const std::vector<int>& nbh,
                       const Eigen::Vector3f& sample, const Eigen::Matrix3f& R,
                       double hand_height) {
  x.clear();
  y.clear();
  z.clear();
  index.clear();
  const Eigen::Matrix3f Rt = R.transpose();
  const float hh = static_cast<float>(hand_height);
  for (int i : nbh) {
    const Eigen::Vector3f p = Rt * (cloud.points[static_cast<size_t>(i)] - sample);
    if (!(p.z() > -hh && p.z() < hh)) continue;
    x.push_back(p.x());
    y.push_back(p.y());
    z.push_back(p.z());
    index.push_back(i);
  }
}

std::vector<double> finger_placements(const HandGeometry& hand, int n) {
  std::vector<double> s(static_cast<size_t>(n));
  const double span = hand.hand_outer_diameter - hand.finger_width;
  for (int i = 0; i < n; ++i) s[static_cast<size_t>(i)] = n == 1 ? span / 2 : span * i / (n - 1);
  return s;
}

void evaluate_fingers(const HandPoints& pts, const HandGeometry& hand,
                      const std::vector<double>& placements, double bite, std::vector<char>& free,
                      int only) {
  const size_t n = placements.size();
  free.assign(n, 0);
  const double bottom = bite - hand.hand_depth;
  const double aperture = hand.hand_outer_diameter - 2 * hand.finger_width;
  const double fw = hand.finger_width;
  std::vector<char> blocked(n, 0);
  bool any = false;
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = pts.x[k];
    if (!(x < bite)) continue;
    if (x < bottom) return;  // the base would hit this point
    any = true;
    const double y = pts.y[k];
    for (size_t i = 0; i < n; ++i) {
      if (only >= 0 && static_cast<int>(i) != only) continue;
      const double right = placements[i], left = right - aperture;
      if ((y > right && y < right + fw) || (y > left - fw && y < left)) blocked[i] = 1;
    }
  }
  if (!any) return;
  for (size_t i = 0; i < n; ++i)
    if (only < 0 || static_cast<int>(i) == only) free[i] = !blocked[i];
}

double push_forward(const HandPoints& pts, const HandGeometry& hand, double center) {
  const double aperture = hand.hand_outer_diameter - 2 * hand.finger_width;
  const double half_outer = hand.hand_outer_diameter / 2, half_in = aperture / 2;
  double bite = hand.hand_depth;  // sample at the base: the deepest useful pose
  for (size_t k = 0; k < pts.size(); ++k) {
    const double y = std::fabs(pts.y[k] - center), x = pts.x[k];
    if (!(y < half_outer)) continue;
    bite = std::min(bite, x + hand.hand_depth);  // base against the point
    if (y > half_in) bite = std::min(bite, x);   // fingertip against the point
  }
  return bite;
}

double closing_region(const HandPoints& pts, const HandGeometry& hand, double bottom, double top,
                      double center, std::vector<int>& inside) {
  inside.clear();
  const double half = (hand.hand_outer_diameter - 2 * hand.finger_width) / 2;
  const double left = center - half, right = center + half;
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = pts.x[k], y = pts.y[k];
    if (x > bottom && x < top && y > left && y < right) {
      inside.push_back(static_cast<int>(k));
      lo = std::min(lo, pts.y[k]);
      hi = std::max(hi, pts.y[k]);
    }
  }
  return inside.empty() ? -1.0 : static_cast<double>(hi - lo);
}

}  // namespace dome::detect
