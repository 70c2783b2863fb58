#include "dome/encoders/geometry.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "dome/engine/error.hpp"

namespace dome {

namespace {
void require_positive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v))
    throw Error(std::string("geometry: ") + name + " must be positive and finite, got " +
                std::to_string(v));
}
}  // namespace

void HandGeometry::validate() const {
  require_positive(finger_width, "finger_width");
  require_positive(hand_outer_diameter, "hand_outer_diameter");
  require_positive(hand_depth, "hand_depth");
  require_positive(hand_height, "hand_height");
  if (!(init_bite >= 0) || !std::isfinite(init_bite))
    throw Error("geometry: init_bite must be >= 0");
  if (hand_outer_diameter <= 2 * finger_width)
    throw Error("geometry: hand_outer_diameter must exceed two finger widths");
}

void ImageGeometry::validate() const {
  require_positive(volume_width, "volume_width");
  require_positive(volume_depth, "volume_depth");
  require_positive(volume_height, "volume_height");
  if (image_size <= 0 || image_size > 4096) throw Error("geometry: image_size must be in 1..4096");
  if (num_channels != 15 && num_channels != 12 && num_channels != 3 && num_channels != 4)
    throw Error("geometry: num_channels must be 15, 12, 3 or 4");
}

void HandFrame::validate(double tolerance) const {
  const Eigen::Matrix3d err = rotation.transpose() * rotation - Eigen::Matrix3d::Identity();
  if (!rotation.allFinite() || err.cwiseAbs().maxCoeff() > tolerance ||
      rotation.determinant() < 0) {
    std::ostringstream os;
    os << "hand frame: rotation is not orthonormal and right-handed (|R^T R - I| = "
       << err.cwiseAbs().maxCoeff() << ", det = " << rotation.determinant() << ")";
    throw Error(os.str());
  }
  if (!sample.allFinite() || !std::isfinite(bottom) || !std::isfinite(top) ||
      !std::isfinite(center))
    throw Error("hand frame: non-finite sample, bottom, top or center");
}

}  // namespace dome
