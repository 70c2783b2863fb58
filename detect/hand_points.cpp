#include "dome/detect/hand_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dome::detect {

namespace {
// floor() without a libm call (baseline x86-64 has no SSE4.1 rounding).
inline long floor_long(double v) {
  const long i = static_cast<long>(v);
  return v < static_cast<double>(i) ? i - 1 : i;
}
}  // namespace

void HandPoints::build(const ProcessedCloud& cloud, const std::vector<int>& nbh,
                       const Eigen::Vector3f& sample, const Eigen::Matrix3f& R,
                       double hand_height) {
  x.clear();
  y.clear();
  z.clear();
  index.clear();
  const Eigen::Vector3f a = R.col(0), b = R.col(1), c = R.col(2);
  const float hh = static_cast<float>(hand_height);
  for (int i : nbh) {
    const Eigen::Vector3f d = cloud.points[static_cast<size_t>(i)] - sample;
    // The height test first: most of a neighbourhood lies outside the hand's height.
    const float pz = c.dot(d);
    if (!(pz > -hh && pz < hh)) continue;
    x.push_back(a.dot(d));
    y.push_back(b.dot(d));
    z.push_back(pz);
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
  // Placements are evenly spaced (s_i = s_0 + i * spacing), so a point at
  // lateral y can only block the placements with s_i in (y - fw, y) (right
  // finger) or in (y + aperture, y + aperture + fw) (left finger): test just
  // those indices, with the exact inequalities.
  const double s0 = placements[0];
  const double spacing = n > 1 ? placements[1] - placements[0] : 1.0;
  const double inv = 1.0 / spacing;
  const long last = static_cast<long>(n) - 1;
  std::vector<char> blocked(n, 0);
  bool any = false;
  auto test_range = [&](double y, double lo, double hi) {
    long a = floor_long((lo - s0) * inv);
    long b = floor_long((hi - s0) * inv) + 1;
    a = std::max(a, 0L);
    b = std::min(b, last);
    if (only >= 0)
      a = std::max(a, static_cast<long>(only)), b = std::min(b, static_cast<long>(only));
    for (long i = a; i <= b; ++i) {
      const double right = placements[static_cast<size_t>(i)], left = right - aperture;
      if ((y > right && y < right + fw) || (y > left - fw && y < left))
        blocked[static_cast<size_t>(i)] = 1;
    }
  };
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = pts.x[k];
    if (!(x < bite)) continue;
    if (x < bottom) return;  // the base would hit this point
    any = true;
    const double y = pts.y[k];
    test_range(y, y - fw, y);
    test_range(y, y + aperture, y + aperture + fw);
  }
  if (!any) return;
  for (size_t i = 0; i < n; ++i)
    if (only < 0 || static_cast<int>(i) == only) free[i] = !blocked[i];
}

double deepest_bite(const HandPoints& pts, const HandGeometry& hand, double right, double bite,
                    double step) {
  const double aperture = hand.hand_outer_diameter - 2 * hand.finger_width, fw = hand.finger_width;
  const double left = right - aperture;
  double min_all = std::numeric_limits<double>::infinity(), min_span = min_all;
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = pts.x[k], y = pts.y[k];
    min_all = std::min(min_all, x);
    if ((y > right && y < right + fw) || (y > left - fw && y < left))
      min_span = std::min(min_span, x);
  }
  // A step to `depth` is free iff no finger-span point has x < depth and no
  // point has x < depth - hand_depth (the tests of evaluate_fingers).
  for (double depth = bite + step; depth <= hand.hand_depth; depth += step) {
    if (min_span < depth || min_all < depth - hand.hand_depth) break;
    bite = depth;
  }
  return bite;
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
