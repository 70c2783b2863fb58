// What one detection returns: the selected grasps (best first), the time
// each stage took and metadata (pipeline, classifier, weights and whether
// they are trained, cloud sizes, candidate counts).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "dome/detect/grasp.hpp"
#include "dome/detect/timings.hpp"

namespace dome::detect {

struct Detection {
  std::vector<Grasp> grasps;
  Timings timings;
  nlohmann::json metadata = nlohmann::json::object();
};

}  // namespace dome::detect
