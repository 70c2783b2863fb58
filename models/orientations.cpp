#include "dome/models/orientations.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace dome::models {

namespace {

std::vector<Eigen::Matrix3f> build_table() {
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Matrix3f> table;
  table.reserve(kDomeOrientations);
  for (int i = 0; i < kDomeDirections; ++i) {
    const double z = 1.0 - (i + 0.5) / kDomeDirections;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = i * golden_angle;
    const Eigen::Vector3d approach(r * std::cos(phi), r * std::sin(phi), z);
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d b0 = (y - y.dot(approach) * approach).normalized();
    const Eigen::Vector3d b90 = approach.cross(b0);
    for (int k = 0; k < kDomeRotations; ++k) {
      const double theta = k * M_PI / kDomeRotations;
      const Eigen::Vector3d binormal = std::cos(theta) * b0 + std::sin(theta) * b90;
      Eigen::Matrix3d R;
      R.col(0) = approach;
      R.col(1) = binormal;
      R.col(2) = approach.cross(binormal);
      table.push_back(R.cast<float>());
    }
  }
  return table;
}

}  // namespace

const std::vector<Eigen::Matrix3f>& quarter_dome_orientations() {
  static const std::vector<Eigen::Matrix3f> table = build_table();
  return table;
}

std::vector<float> quarter_dome_table_flat() {
  std::vector<float> flat;
  flat.reserve(kDomeOrientations * 9);
  for (const Eigen::Matrix3f& R : quarter_dome_orientations())
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) flat.push_back(R(row, col));
  return flat;
}

}  // namespace dome::models
