// Grasps as files: JSON (one object: "grasps" best first, "timings_s" per
// stage with "total", "metadata"), CSV (one row per grasp), and a JSON
// reader back into the C++ types. Keys per grasp (docs/detect.md):
//   position        hand base centre (GPD's grasp position), metres
//   center          closing-region centre, metres
//   quaternion_wxyz rotation with columns approach, binormal, axis
//   approach, binormal, axis   the rotation's columns
//   width, score (0..1), raw_score, sample (the sampled point),
//   sample_index, orientation_index, finger_placement,
//   closing_region {bottom, top, lateral_center} (hand-frame metres from the sample),
//   antipodal {left_viable, right_viable}, pipeline, weights
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "dome/detect/detection.hpp"

namespace dome::detect {

nlohmann::json grasp_to_json(const Grasp& g);
// Throws dome::Error naming the missing or malformed key.
Grasp grasp_from_json(const nlohmann::json& j);

nlohmann::json detection_to_json(const Detection& d);
Detection detection_from_json(const nlohmann::json& j);

void write_json(const Detection& d, const std::string& path);
Detection read_json(const std::string& path);

// Header + one row per grasp: rank, score, raw_score, width, position xyz,
// quaternion wxyz, approach xyz, binormal xyz, axis xyz, center xyz, sample xyz.
std::string detection_to_csv(const Detection& d);
void write_csv(const Detection& d, const std::string& path);

}  // namespace dome::detect
