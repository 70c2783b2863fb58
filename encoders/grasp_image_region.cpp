// GraspImageEncoder::region_box: the world box of the points one candidate's
// image can use, so that a caller with many points and few candidates can
// build the encoder cloud from the points near the candidates only. The box
// is the one encode_one scans (grasp_image.cpp), grown by a millimetre so
// that rounding in either place cannot drop a point.
#include <algorithm>
#include <cmath>

#include "dome/encoders/grasp_image.hpp"

namespace dome {

void GraspImageEncoder::region_box(const HandFrame& f, Eigen::Vector3d& lo,
                                   Eigen::Vector3d& hi) const {
  const double radius = neighbourhood_radius(), margin = 1e-3;
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius + margin);
  lo = f.sample - r;
  hi = f.sample + r;
  if (kind_ == GraspImageKind::Gpd15) return;
  // Hand-frame box of the cuboid and the closing region.
  const double chalf = (hand_.hand_outer_diameter - 2 * hand_.finger_width) / 2;
  const double blo[3] = {f.bottom, std::min(f.center - image_.volume_width / 2, f.center - chalf),
                         -std::max(image_.volume_height, hand_.hand_height)};
  const double bhi[3] = {std::max(f.bottom + image_.volume_depth, f.top),
                         std::max(f.center + image_.volume_width / 2, f.center + chalf),
                         std::max(image_.volume_height, hand_.hand_height)};
  for (int j = 0; j < 3; ++j) {
    double c = f.sample[j], h = margin;
    for (int k = 0; k < 3; ++k) {
      c += f.rotation(j, k) * 0.5 * (blo[k] + bhi[k]);
      h += std::fabs(f.rotation(j, k)) * 0.5 * (bhi[k] - blo[k]);
    }
    lo[j] = std::max(lo[j], c - h);
    hi[j] = std::min(hi[j], c + h);
  }
}

}  // namespace dome
