// GPD's geometric grasp candidates (SPEC section 7): at each sampled point a
// local frame from the covariance of the normals within nn_radius, then for
// each of num_orientations rotations about the chosen hand axes the finger
// placements are tested for finger and palm collisions, the most centred
// free one is kept, the hand is pushed forward ("deepened") in steps until it
// would collide, and the candidate is kept if points lie between the fingers.
// Every candidate carries its antipodal counts (detect/antipodal.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/grasp.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome::detect {

// Columns: normal (toward the camera side), binormal = curvature_axis x
// normal, curvature axis (the direction of least normal variation).
struct LocalFrame {
  Eigen::Vector3d sample = Eigen::Vector3d::Zero();
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  int neighbors = 0;
  Eigen::Vector3d normal() const { return frame.col(0); }
  Eigen::Vector3d binormal() const { return frame.col(1); }
  Eigen::Vector3d curvature_axis() const { return frame.col(2); }
};

LocalFrame estimate_local_frame(const ProcessedCloud& cloud, const Eigen::Vector3f& sample,
                                double nn_radius);

// The hand rotation (columns approach, binormal, axis) for a rotation by
// `angle` about hand axis `axis` of the local frame (2 = curvature axis,
// GPD's default: approach = -cos(a) n + sin(a) b, binormal = sin(a) n +
// cos(a) b, axis = -c; 0 = normal and 1 = binormal rotate the same base pose
// about those axes).
Eigen::Matrix3d hand_orientation(const LocalFrame& frame, int axis, double angle);

// GPD's angles: linspace(-pi/2, pi/2, n + 1) without the last.
std::vector<double> hand_angles(int num_orientations);

// `count` distinct indices in [0, size), sorted, reproducible for a seed
// (all indices if count >= size).
std::vector<int> draw_samples(size_t size, int count, uint64_t seed);

struct CandidateStats {
  int samples = 0, orientations = 0, candidates = 0;
};

// Candidates for the given sample indices, grouped by sample in the order
// given, orientations in order within a sample. Identical for every thread
// count.
std::vector<Grasp> gpd_candidates(const ProcessedCloud& cloud, const std::vector<int>& samples,
                                  const DetectorConfig& config, ThreadPool& pool,
                                  CandidateStats* stats = nullptr);

}  // namespace dome::detect
