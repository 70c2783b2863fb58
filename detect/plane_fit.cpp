#include "dome/detect/plane_fit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace dome::detect {

bool smallest_eigenvector(const Eigen::Matrix3d& C, Eigen::Vector3d& normal) {
  const double scale = C.cwiseAbs().maxCoeff();
  if (!std::isfinite(scale) || !(scale > 0)) return false;
  const Eigen::Matrix3d A = C / scale;  // entries in [-1, 1]
  // det(A - l I) = -l^3 + c2 l^2 - c1 l + c0.
  const double c2 = A.trace();
  const double c1 = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1) + A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2) +
                    A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2);
  const double c0 = A(0, 0) * (A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2)) -
                    A(0, 1) * (A(0, 1) * A(2, 2) - A(1, 2) * A(0, 2)) +
                    A(0, 2) * (A(0, 1) * A(1, 2) - A(1, 1) * A(0, 2));
  double l = 0;
  for (int it = 0; it < 60; ++it) {
    const double p = ((c2 - l) * l - c1) * l + c0;
    const double dp = (2 * c2 - 3 * l) * l - c1;
    if (!(p > 0) || !(dp < 0)) break;  // at (or, by rounding, past) the root
    const double step = -p / dp;
    l += step;
    if (step <= 1e-15 * (1 + l)) break;
  }
  const Eigen::Matrix3d M = A - l * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d r0 = M.row(0), r1 = M.row(1), r2 = M.row(2);
  const Eigen::Vector3d a = r0.cross(r1), b = r0.cross(r2), c = r1.cross(r2);
  const double na = a.squaredNorm(), nb = b.squaredNorm(), nc = c.squaredNorm();
  const Eigen::Vector3d& v = na >= nb && na >= nc ? a : (nb >= nc ? b : c);
  const double nv = std::max({na, nb, nc});
  // The longest cross product is ~ (l2 - l1)(l3 - l1) (scaled): below this
  // the two smallest eigenvalues are too close for the normal to be stable.
  if (!(nv > 1e-18)) return false;
  normal = v / std::sqrt(nv);
  return true;
}

}  // namespace dome::detect
