// Selecting grasps among the scored candidates (SPEC section 7): aperture and
// workspace limits, GPD's clustering of geometrically aligned grasps
// (min_inliers), an optional approach-direction filter, then the top N by
// score. Every step keeps the input order among ties, so the selection is
// deterministic.
#pragma once

#include <vector>

#include "dome/detect/config.hpp"
#include "dome/detect/grasp.hpp"

namespace dome::detect {

// Width within [min_aperture, max_aperture].
bool aperture_ok(const Grasp& g, const DetectorConfig& c);
// The hand's four outline corners (base and fingertips at both outer
// edges) inside workspace_grasps.
bool workspace_ok(const Grasp& g, const DetectorConfig& c);
// Angle between the approach and config.approach_direction below approach_thresh_rad.
bool approach_ok(const Grasp& g, const DetectorConfig& c);

// Keeps the grasps with at least min_inliers other grasps aligned with them:
// hand axes within 12 degrees, positions within 7 cm, and the other's
// position within 5 mm of the line through this grasp along its axis (GPD's criteria, see
// docs/detect.md). min_inliers = 0 keeps everything.
std::vector<Grasp> cluster_grasps(const std::vector<Grasp>& grasps, int min_inliers);

// Best first: score, then raw score, then sample and orientation index.
void sort_by_score(std::vector<Grasp>& grasps);

// All filters, clustering, sort, top num_selected.
std::vector<Grasp> select_grasps(std::vector<Grasp> grasps, const DetectorConfig& c);

}  // namespace dome::detect
