#include "dome/train/grippers.hpp"

#include "dome/engine/error.hpp"

namespace dome::train {

std::vector<std::string> gripper_names() { return {"gpd-default", "robotiq-2f85"}; }

Gripper gripper_by_name(const std::string& name) {
  Gripper g;
  g.name = name;
  if (name == "gpd-default") {
    // HandGeometry's and ImageGeometry's defaults are GPD's.
  } else if (name == "robotiq-2f85") {
    g.hand.finger_width = 0.008;
    g.hand.hand_outer_diameter = 0.085 + 2 * 0.008;
    g.hand.hand_depth = 0.038;
    g.hand.hand_height = 0.011;  // half the pad width
    g.hand.init_bite = 0.01;
    g.image.volume_width = 0.085;
    g.image.volume_depth = 0.038;
    g.image.volume_height = 0.011;
  } else {
    throw Error("unknown gripper '" + name + "' (grippers: gpd-default, robotiq-2f85)");
  }
  g.hand.validate();
  g.image.validate();
  return g;
}

}  // namespace dome::train
