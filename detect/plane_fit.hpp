// The normal of a plane fit: the eigenvector of the smallest eigenvalue of a
// symmetric positive semi-definite 3 x 3 covariance, without trigonometry.
// The smallest root of the characteristic polynomial is found by Newton's
// method from 0 (monotone there: the cubic is decreasing and convex below its
// smallest root), the eigenvector as the longest cross product of two rows of
// C - lambda I. About 3x cheaper than Eigen's closed form (atan2, sincos);
// when the two smallest eigenvalues are nearly equal (no well-defined
// normal) it reports failure and the caller falls back to Eigen.
#pragma once

#include <Eigen/Core>

namespace dome::detect {

// Unit eigenvector of C's smallest eigenvalue (up to sign); false if C is not
// finite, zero, or its smallest eigenvalue is (nearly) repeated.
bool smallest_eigenvector(const Eigen::Matrix3d& C, Eigen::Vector3d& normal);

}  // namespace dome::detect
