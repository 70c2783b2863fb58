#include "dome/detect/quarter_dome.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dome/detect/hand_points.hpp"
#include "dome/detect/hand_search.hpp"
#include "dome/engine/error.hpp"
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

void gather_for_push(const ProcessedCloud& cloud, int sample_index, const HandGeometry& hand,
                     QdScratch& s) {
  // radius_search's float radius, so the point set is the same.
  const GridIndex* grid = cloud.grid();
  if (!grid) throw Error("quarter dome: the processed cloud has no search index");
  gather_local(*grid, cloud.points[static_cast<size_t>(sample_index)],
               static_cast<float>(hand_reach(hand)), nullptr, 0.f, s.local);
  const size_t padded = s.local.padded();
  if (s.x.size() < padded) s.x.resize(padded), s.y.resize(padded);
}

bool pushed_grasp_local(const ProcessedCloud& cloud, int sample_index, const Eigen::Matrix3d& R,
                        const DetectorConfig& cfg, QdScratch& s, Grasp& g, bool contacts) {
  const HandGeometry& h = cfg.hand;
  const Eigen::Vector3f sample = cloud.points[static_cast<size_t>(sample_index)];
  const Eigen::Matrix3f Rf = R.cast<float>();
  const size_t padded = s.local.padded();
  to_hand_frame(s.local, Rf, static_cast<float>(h.hand_height), s.x.data(), s.y.data());
  // push_forward (hand_points.cpp) with center 0: the base stops at the
  // nearest point with |y| < outer/2, the fingertips at the nearest with
  // aperture/2 < |y| < outer/2; min over points of (x + depth) in double is
  // (min x) + depth since rounding is monotone.
  const double aperture = h.hand_outer_diameter - 2 * h.finger_width;
  const double ho = h.hand_outer_diameter / 2, hi_ = aperture / 2;
  const FloatSpan across = FloatSpan::open(-ho, ho);
  const float min_base = min_x_in_spans(s.x.data(), s.y.data(), padded, across, across);
  const float min_finger = min_x_in_spans(s.x.data(), s.y.data(), padded, FloatSpan::open(hi_, ho),
                                          FloatSpan::open(-ho, -hi_));
  double bite = h.hand_depth;
  bite = std::min(bite, static_cast<double>(min_base) + h.hand_depth);
  bite = std::min(bite, static_cast<double>(min_finger));
  if (!(bite > 0)) return false;
  const double bottom = bite - h.hand_depth, top = bite;
  float lo = 0, hi = 0;
  points_in_box(s.x.data(), s.y.data(), padded, FloatSpan::open(bottom, top),
                FloatSpan::open(-hi_, hi_), s.inside, lo, hi);
  if (s.inside.empty()) return false;
  g = Grasp();
  g.hand.sample = sample.cast<double>();
  g.hand.rotation = R;
  g.hand.bottom = bottom;
  g.hand.top = top;
  g.hand.center = 0;
  g.width = static_cast<double>(hi - lo);
  g.sample_index = sample_index;
  g.pipeline = "qd";
  if (!contacts) return true;
  const Eigen::Vector3f b = Rf.col(1);
  const AntipodalResult a =
      antipodal_contacts(s.y.data(), s.inside, lo, hi, AntipodalParams::from(cfg), [&](int k) {
        return cloud.normals[static_cast<size_t>(s.local.index[static_cast<size_t>(k)])].dot(b);
      });
  g.left_viable = a.left_viable;
  g.right_viable = a.right_viable;
  return true;
}

std::vector<float> antipodal_orientation_scores(const ProcessedCloud& cloud, int sample_index,
                                                const std::vector<Eigen::Matrix3d>& orientations,
                                                const DetectorConfig& cfg) {
  thread_local QdScratch scratch;
  gather_for_push(cloud, sample_index, cfg.hand, scratch);
  std::vector<float> scores(orientations.size(), -1.f);
  Grasp g;
  for (size_t i = 0; i < orientations.size(); ++i)
    if (pushed_grasp_local(cloud, sample_index, orientations[i], cfg, scratch, g))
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
