#include "dome/detect/quarter_dome.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dome/detect/hand_points.hpp"
#include "dome/models/orientations.hpp"

namespace dome::detect {

std::vector<Eigen::Matrix3d> dome_orientations(const Eigen::Matrix3d& camera_rotation) {
  std::vector<Eigen::Matrix3d> out;
  for (const auto& R : models::quarter_dome_orientations())
    out.push_back(camera_rotation * R.cast<double>());
  return out;
}

double hand_reach(const HandGeometry& h) {
  // Points farther than the hand's depth ahead of or behind the sample, or
  // outside its width and height, never constrain the push.
  return std::sqrt(h.hand_depth * h.hand_depth + std::pow(h.hand_outer_diameter / 2, 2) +
                   h.hand_height * h.hand_height) +
         1e-4;
}

bool pushed_grasp(const ProcessedCloud& cloud, int sample_index, const std::vector<int>& nbh,
                  const Eigen::Matrix3d& R, const DetectorConfig& cfg, Grasp& g) {
  thread_local HandPoints pts;
  thread_local std::vector<int> inside;
  const Eigen::Vector3f sample = cloud.points[static_cast<size_t>(sample_index)];
  const Eigen::Matrix3f Rf = R.cast<float>();
  pts.build(cloud, nbh, sample, Rf, cfg.hand.hand_height);
  const double bite = push_forward(pts, cfg.hand, 0.0);
  if (!(bite > 0)) return false;
  const double bottom = bite - cfg.hand.hand_depth, top = bite;
  const double width = closing_region(pts, cfg.hand, bottom, top, 0.0, inside);
  if (width < 0) return false;
  g = Grasp();
  g.hand.sample = sample.cast<double>();
  g.hand.rotation = R;
  g.hand.bottom = bottom;
  g.hand.top = top;
  g.hand.center = 0;
  g.width = width;
  g.sample_index = sample_index;
  g.pipeline = "qd";
  const AntipodalResult a = antipodal_test(cloud, pts, inside, Rf, AntipodalParams::from(cfg));
  g.left_viable = a.left_viable;
  g.right_viable = a.right_viable;
  return true;
}

std::vector<float> antipodal_orientation_scores(const ProcessedCloud& cloud, int sample_index,
                                                const std::vector<Eigen::Matrix3d>& orientations,
                                                const DetectorConfig& cfg) {
  thread_local std::vector<int> nbh;
  thread_local std::vector<float> d2;
  cloud.radius_search(cloud.points[static_cast<size_t>(sample_index)], hand_reach(cfg.hand), nbh,
                      d2);
  std::vector<float> scores(orientations.size(), -1.f);
  Grasp g;
  for (size_t i = 0; i < orientations.size(); ++i)
    if (pushed_grasp(cloud, sample_index, nbh, orientations[i], cfg, g))
      scores[i] = static_cast<float>(
          AntipodalResult{g.left_viable, g.right_viable, 0, 0}.score(cfg.min_viable));
  return scores;
}

std::vector<int> top_k(const float* scores, int n, int k) {
  std::vector<int> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  k = std::min(k, n);
  std::partial_sort(idx.begin(), idx.begin() + k, idx.end(), [scores](int a, int b) {
    return scores[a] != scores[b] ? scores[a] > scores[b] : a < b;
  });
  idx.resize(static_cast<size_t>(k));
  return idx;
}

}  // namespace dome::detect
