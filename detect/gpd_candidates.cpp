#include "dome/detect/gpd_candidates.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/grid_index.hpp"
#include "dome/detect/hand_points.hpp"
#include "dome/detect/hand_search.hpp"
#include "dome/detect/local_points.hpp"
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

// What every sample's search shares: the hand's limits as exact float spans
// (detect/hand_search.hpp) and the orientation angles.
struct SearchSetup {
  const DetectorConfig& cfg;
  std::vector<double> angles, placements;
  std::vector<FloatSpan> right_span, left_span;  // per placement: the two fingers
  double aperture = 0;
  float bite_limit = 0;  // x < init_bite
  double radius = 0;     // of the neighbourhood searched
  SearchSetup(const DetectorConfig& c)
      : cfg(c),
        angles(hand_angles(c.num_orientations)),
        placements(finger_placements(c.hand, c.num_finger_placements)) {
    const HandGeometry& hand = c.hand;
    const double fw = hand.finger_width;
    aperture = hand.hand_outer_diameter - 2 * fw;
    // The finger spans of evaluate_fingers / deepest_bite: y in (right,
    // right + fw) or (left - fw, left), left = right - aperture.
    for (double right : placements) {
      const double left = right - aperture;
      right_span.push_back(FloatSpan::open(right, right + fw));
      left_span.push_back(FloatSpan::open(left - fw, left));
    }
    bite_limit = float_above(hand.init_bite);
    radius = std::max(
        {hand.hand_outer_diameter - hand.finger_width, hand.hand_depth, hand.hand_height / 2});
  }
};

// Per-thread buffers, grown once and reused for every sample.
struct Scratch {
  LocalPoints local;
  std::vector<float> x, y, lateral_blockers;
  std::vector<int> inside, free_idx;
};

// GPD's deepen-hand steps (as deepest_bite in detect/hand_points.cpp): a
// step to `depth` is free iff no finger-span point has x < depth and no point
// has x < depth - hand_depth.
double deepen(double bite, double min_span, double min_all, const HandGeometry& hand, double step) {
  for (double depth = bite + step; depth <= hand.hand_depth; depth += step) {
    if (min_span < depth || min_all < depth - hand.hand_depth) break;
    bite = depth;
  }
  return bite;
}

// Candidates at one sample, appended to `out`.
void search_sample(const ProcessedCloud& cloud, const GridIndex& grid, int sample_index,
                   const SearchSetup& setup, Scratch& s, std::vector<Grasp>& out,
                   int& orientations) {
  const DetectorConfig& cfg = setup.cfg;
  const HandGeometry& hand = cfg.hand;
  const Eigen::Vector3f sample = cloud.points[static_cast<size_t>(sample_index)];
  const LocalFrame frame = estimate_local_frame(cloud, sample, cfg.nn_radius);
  const float radius = static_cast<float>(setup.radius);
  const float hh = static_cast<float>(hand.hand_height);
  const AntipodalParams ap = AntipodalParams::from(cfg);
  const double bite0 = hand.init_bite, bottom0 = bite0 - hand.hand_depth;
  const size_t num_placements = setup.placements.size();
  int gathered_axis = -1;  // which neighbourhood s.local holds: 2 = slab, 0 = full sphere
  for (size_t ai = 0; ai < cfg.hand_axes.size(); ++ai) {
    // Rotations about the curvature axis keep the hand's height axis: the
    // neighbourhood is cropped to the height slab once (with a margin; the
    // exact test is applied per orientation). Other axes scan the sphere.
    const int want = cfg.hand_axes[ai] == 2 ? 2 : 0;
    if (want != gathered_axis) {
      const Eigen::Vector3f c = frame.curvature_axis().cast<float>();
      gather_local(grid, sample, radius, want == 2 ? &c : nullptr, hh + 1e-5f, s.local);
      gathered_axis = want;
      const size_t padded = s.local.padded();
      if (s.x.size() < padded) s.x.resize(padded), s.y.resize(padded);
    }
    const size_t padded = s.local.padded();
    for (size_t k = 0; k < setup.angles.size(); ++k) {
      ++orientations;
      const Eigen::Matrix3d R = hand_orientation(frame, cfg.hand_axes[ai], setup.angles[k]);
      const Eigen::Matrix3f Rf = R.cast<float>();
      const float min_all = to_hand_frame(s.local, Rf, hh, s.x.data(), s.y.data());
      // evaluate_fingers: a point behind the base blocks every placement, and
      // with no point in front of the fingertips nothing is grasped.
      const double mn = min_all;
      if (mn < std::min(bite0, bottom0) || !(mn < bite0)) continue;
      const size_t blockers =
          lateral_below(s.x.data(), s.y.data(), padded, setup.bite_limit, s.lateral_blockers);
      const size_t blockers_padded = (blockers + 3) / 4 * 4;
      s.free_idx.clear();
      for (size_t i = 0; i < num_placements; ++i)
        if (!any_in_spans(s.lateral_blockers.data(), blockers_padded, setup.right_span[i],
                          setup.left_span[i]))
          s.free_idx.push_back(static_cast<int>(i));
      if (s.free_idx.empty()) continue;
      // The most centred free placement (for an even count, the lower middle).
      const int placement = s.free_idx[(s.free_idx.size() - 1) / 2];
      const size_t p = static_cast<size_t>(placement);
      double bite = bite0;
      if (cfg.deepen_hand) {
        const double min_span =
            min_x_in_spans(s.x.data(), s.y.data(), padded, setup.right_span[p], setup.left_span[p]);
        bite = deepen(bite, min_span, mn, hand, cfg.deepen_step);
      }
      const double center = setup.placements[p] - setup.aperture / 2;
      const double bottom = bite - hand.hand_depth, top = bite;
      // closing_region: bottom < x < top, |y - center| < aperture / 2.
      const double half = (hand.hand_outer_diameter - 2 * hand.finger_width) / 2;
      float lo = 0, hi = 0;
      points_in_box(s.x.data(), s.y.data(), padded, FloatSpan::open(bottom, top),
                    FloatSpan::open(center - half, center + half), s.inside, lo, hi);
      if (s.inside.empty()) continue;  // nothing between the fingers
      Grasp g;
      g.hand.sample = sample.cast<double>();
      g.hand.rotation = R;
      g.hand.bottom = bottom;
      g.hand.top = top;
      g.hand.center = center;
      g.width = static_cast<double>(hi - lo);
      g.sample_index = sample_index;
      g.orientation_index = static_cast<int>(ai * setup.angles.size() + k);
      g.finger_placement = placement;
      const Eigen::Vector3f b = Rf.col(1);
      const AntipodalResult a = antipodal_contacts(s.y.data(), s.inside, lo, hi, ap, [&](int i) {
        return cloud.normals[static_cast<size_t>(s.local.index[static_cast<size_t>(i)])].dot(b);
      });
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
  const SearchSetup setup(config);
  // A grid for the hand-sized neighbourhoods: cells of a quarter of the
  // hand's reach keep the rows a query visits few (~80) while the slab
  // culling of gather_local still skips most of the box.
  const GridIndex grid(cloud.points, setup.radius / 4);
  std::vector<std::vector<Grasp>> per_sample(samples.size());
  std::vector<int> orientations(samples.size(), 0);
  std::vector<Scratch> scratch(static_cast<size_t>(pool.size()));
  pool.parallel_for(static_cast<int>(samples.size()), [&](int i, int thread) {
    const size_t u = static_cast<size_t>(i);
    search_sample(cloud, grid, samples[u], setup, scratch[static_cast<size_t>(thread)],
                  per_sample[u], orientations[u]);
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
