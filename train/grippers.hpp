// Named gripper geometries for training and detection. A gripper fixes the
// hand geometry (collision and antipodal tests, candidate search) and the
// grasp-image volume (the encoders' cuboid: aperture x finger length x hand
// height, as GPD's defaults relate to GPD's hand).
#pragma once

#include <string>
#include <vector>

#include "dome/encoders/geometry.hpp"

namespace dome::train {

struct Gripper {
  std::string name;
  HandGeometry hand;
  ImageGeometry image;
  double max_aperture = 0.085;  // the detector's aperture filter (m)
};

// "gpd-default": GPD's hand (10 cm aperture, 6 cm fingers) and image volume.
// "robotiq-2f85": a Robotiq 2F-85-like hand: 85 mm stroke, 8 mm thick
// fingers, 38 mm pads 22 mm wide.
Gripper gripper_by_name(const std::string& name);  // throws dome::Error
std::vector<std::string> gripper_names();

}  // namespace dome::train
