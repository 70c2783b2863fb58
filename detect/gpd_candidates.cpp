#include "dome/detect/gpd_candidates.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/hand_points.hpp"
#include "dome/engine/error.hpp"

namespace dome::detect {

LocalFrame estimate_local_frame(const ProcessedCloud& cloud, const Eigen::Vector3f& sample,
                                double nn_radius) {
  thread_local std::vector<int> idx;
  thread_local std::vector<float> d2;
  cloud.radius_search(sample, nn_radius, idx, d2);
  LocalFrame f;
  f.sample = sample.cast<double>();
  f.neighbors = static_cast<int>(idx.size());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d n = cloud.normals[static_cast<size_t>(i)].cast<double>();
    M += n * n.transpose();
    sum += n;
  }
  if (idx.empty()) return f;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  Eigen::Vector3d normal = es.eigenvectors().col(2);  // largest eigenvalue
  if (normal.dot(sum) < 0) normal = -normal;
  const Eigen::Vector3d curvature = es.eigenvectors().col(0).normalized();  // smallest
  const Eigen::Vector3d binormal = curvature.cross(normal).normalized();
  f.frame.col(0) = normal.normalized();
  f.frame.col(1) = binormal;
  f.frame.col(2) = curvature;
  return f;
}

Eigen::Matrix3d hand_orientation(const LocalFrame& frame, int axis, double a) {
  const Eigen::Vector3d n = frame.normal(), b = frame.binormal(), c = frame.curvature_axis();
  const double ca = std::cos(a), sa = std::sin(a);
  Eigen::Vector3d approach, binormal;
  if (axis == 2) {
    approach = -ca * n + sa * b;
    binormal = sa * n + ca * b;
  } else if (axis == 0) {
    approach = -n;
    binormal = ca * b + sa * c;
  } else {
    approach = -ca * n + sa * c;
    binormal = b;
  }
  Eigen::Matrix3d R;
  R.col(0) = approach.normalized();
  R.col(1) = binormal.normalized();
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

std::vector<double> hand_angles(int n) {
  std::vector<double> a(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) a[static_cast<size_t>(k)] = -M_PI / 2 + M_PI * k / n;
  return a;
}

std::vector<int> draw_samples(size_t size, int count, uint64_t seed) {
  std::vector<int> all(size);
  std::iota(all.begin(), all.end(), 0);
  if (count < 0) throw Error("draw_samples: negative count");
  if (static_cast<size_t>(count) >= size) return all;
  // Partial Fisher-Yates on raw 64-bit draws (no std:: distribution, so every
  // standard library gives the same samples for a seed).
  std::mt19937_64 rng(seed);
  for (size_t i = 0; i < static_cast<size_t>(count); ++i) {
    const size_t j = i + static_cast<size_t>(rng() % (size - i));
    std::swap(all[i], all[j]);
  }
  all.resize(static_cast<size_t>(count));
  std::sort(all.begin(), all.end());
  return all;
}

namespace {

// Candidates at one sample, appended to `out`.
void search_sample(const ProcessedCloud& cloud, int sample_index, const DetectorConfig& cfg,
                   const std::vector<double>& angles, const std::vector<double>& placements,
                   std::vector<Grasp>& out, int& orientations) {
  thread_local std::vector<int> nbh, inside, slab;
  thread_local std::vector<float> d2;
  thread_local std::vector<char> free;
  thread_local HandPoints pts;
  const HandGeometry& hand = cfg.hand;
  const Eigen::Vector3f sample = cloud.points[static_cast<size_t>(sample_index)];
  const LocalFrame frame = estimate_local_frame(cloud, sample, cfg.nn_radius);
  const double radius = std::max(
      {hand.hand_outer_diameter - hand.finger_width, hand.hand_depth, hand.hand_height / 2});
  cloud.radius_search(sample, radius, nbh, d2);
  const double aperture = hand.hand_outer_diameter - 2 * hand.finger_width;
  const AntipodalParams ap = AntipodalParams::from(cfg);
  for (size_t ai = 0; ai < cfg.hand_axes.size(); ++ai) {
    // Rotations about the curvature axis share the hand axis: crop the
    // neighbourhood to the hand's height slab once (with a margin; build()
    // applies the exact test per orientation).
    const std::vector<int>* source = &nbh;
    if (cfg.hand_axes[ai] == 2) {
      const Eigen::Vector3f c = frame.curvature_axis().cast<float>();
      const float limit = static_cast<float>(hand.hand_height) + 1e-5f;
      slab.clear();
      for (int i : nbh)
        if (std::fabs(c.dot(cloud.points[static_cast<size_t>(i)] - sample)) < limit)
          slab.push_back(i);
      source = &slab;
    }
    for (size_t k = 0; k < angles.size(); ++k) {
      ++orientations;
      const Eigen::Matrix3d R = hand_orientation(frame, cfg.hand_axes[ai], angles[k]);
      const Eigen::Matrix3f Rf = R.cast<float>();
      pts.build(cloud, *source, sample, Rf, hand.hand_height);
      double bite = hand.init_bite;
      evaluate_fingers(pts, hand, placements, bite, free);
      std::vector<int> free_idx;
      for (size_t i = 0; i < free.size(); ++i)
        if (free[i]) free_idx.push_back(static_cast<int>(i));
      if (free_idx.empty()) continue;
      // The most centred free placement (for an even count, the lower middle).
      const int placement = free_idx[(free_idx.size() - 1) / 2];
      if (cfg.deepen_hand)
        bite = deepest_bite(pts, hand, placements[static_cast<size_t>(placement)], bite,
                            cfg.deepen_step);
      const double center = placements[static_cast<size_t>(placement)] - aperture / 2;
      const double bottom = bite - hand.hand_depth, top = bite;
      const double width = closing_region(pts, hand, bottom, top, center, inside);
      if (width < 0) continue;  // nothing between the fingers
      Grasp g;
      g.hand.sample = sample.cast<double>();
      g.hand.rotation = R;
      g.hand.bottom = bottom;
      g.hand.top = top;
      g.hand.center = center;
      g.width = width;
      g.sample_index = sample_index;
      g.orientation_index = static_cast<int>(ai * angles.size() + k);
      g.finger_placement = placement;
      const AntipodalResult a = antipodal_test(cloud, pts, inside, Rf, ap);
      g.left_viable = a.left_viable;
      g.right_viable = a.right_viable;
      g.pipeline = "gpd";
      out.push_back(std::move(g));
    }
  }
}

}  // namespace

std::vector<Grasp> gpd_candidates(const ProcessedCloud& cloud, const std::vector<int>& samples,
                                  const DetectorConfig& config, ThreadPool& pool,
                                  CandidateStats* stats) {
  config.validate();
  for (int s : samples)
    if (s < 0 || static_cast<size_t>(s) >= cloud.size())
      throw Error("gpd candidates: sample index " + std::to_string(s) + " outside the cloud of " +
                  std::to_string(cloud.size()) + " points");
  const std::vector<double> angles = hand_angles(config.num_orientations);
  const std::vector<double> placements =
      finger_placements(config.hand, config.num_finger_placements);
  std::vector<std::vector<Grasp>> per_sample(samples.size());
  std::vector<int> orientations(samples.size(), 0);
  pool.parallel_for(static_cast<int>(samples.size()), [&](int i, int) {
    const size_t u = static_cast<size_t>(i);
    search_sample(cloud, samples[u], config, angles, placements, per_sample[u], orientations[u]);
  });
  std::vector<Grasp> out;
  CandidateStats st;
  st.samples = static_cast<int>(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    st.orientations += orientations[i];
    for (auto& g : per_sample[i]) out.push_back(std::move(g));
  }
  st.candidates = static_cast<int>(out.size());
  if (stats) *stats = st;
  return out;
}

}  // namespace dome::detect
