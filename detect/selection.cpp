#include "dome/detect/selection.hpp"

#include <algorithm>
#include <cmath>

namespace dome::detect {

bool aperture_ok(const Grasp& g, const DetectorConfig& c) {
  return g.width >= c.min_aperture && g.width <= c.max_aperture;
}

bool workspace_ok(const Grasp& g, const DetectorConfig& c) {
  const double half = c.hand.hand_outer_diameter / 2;
  for (double x : {g.hand.bottom, g.hand.top})
    for (double y : {g.hand.center - half, g.hand.center + half}) {
      const Eigen::Vector3d p = g.hand.rotation * Eigen::Vector3d(x, y, 0) + g.hand.sample;
      if (!c.workspace_grasps.contains(p)) return false;
    }
  return true;
}

bool approach_ok(const Grasp& g, const DetectorConfig& c) {
  const double cosang = g.hand.approach().dot(c.approach_direction.normalized());
  return std::acos(std::clamp(cosang, -1.0, 1.0)) < c.approach_thresh_rad;
}

std::vector<Grasp> cluster_grasps(const std::vector<Grasp>& grasps, int min_inliers) {
  if (min_inliers <= 0) return grasps;
  // GPD's alignment test: parallel hand axes, close positions, and each
  // other's position near the line through this grasp along its axis.
  const double cos_axis = std::cos(12.0 * M_PI / 180.0);
  const double max_dist = 0.07, axis_dist = 0.005;
  std::vector<Grasp> out;
  for (size_t i = 0; i < grasps.size(); ++i) {
    const Eigen::Vector3d pi = grasps[i].position(), ai = grasps[i].hand.axis();
    int inliers = 0;
    for (size_t j = 0; j < grasps.size() && inliers < min_inliers; ++j) {
      if (j == i) continue;
      const Eigen::Vector3d d = grasps[j].position() - pi;
      if (std::fabs(grasps[j].hand.axis().dot(ai)) < cos_axis) continue;
      if (d.norm() > max_dist) continue;
      if ((d - d.dot(ai) * ai).norm() > axis_dist) continue;
      ++inliers;
    }
    if (inliers >= min_inliers) out.push_back(grasps[i]);
  }
  return out;
}

void sort_by_score(std::vector<Grasp>& grasps) {
  std::stable_sort(grasps.begin(), grasps.end(), [](const Grasp& a, const Grasp& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.raw_score != b.raw_score) return a.raw_score > b.raw_score;
    if (a.sample_index != b.sample_index) return a.sample_index < b.sample_index;
    return a.orientation_index < b.orientation_index;
  });
}

std::vector<Grasp> select_grasps(std::vector<Grasp> grasps, const DetectorConfig& c) {
  std::vector<Grasp> kept;
  kept.reserve(grasps.size());
  for (auto& g : grasps) {
    if (!aperture_ok(g, c) || !workspace_ok(g, c)) continue;
    if (c.filter_approach_direction && !approach_ok(g, c)) continue;
    if (g.score < c.min_score) continue;
    kept.push_back(std::move(g));
  }
  kept = cluster_grasps(kept, c.min_inliers);
  sort_by_score(kept);
  if (kept.size() > static_cast<size_t>(c.num_selected))
    kept.resize(static_cast<size_t>(c.num_selected));
  return kept;
}

}  // namespace dome::detect
