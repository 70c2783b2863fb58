// The quarter-dome pipeline's geometric core (SPEC sections 4 and 6): at a
// sampled point, each of the 196 orientations of models/orientations.hpp
// (camera frame, rotated into the cloud's frame) with the closing region
// centred on the point, the hand pushed forward along its approach until it
// touches the cloud (computed directly, detect/hand_points.hpp), the points
// between the fingers and their antipodal counts.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/grasp.hpp"
#include "dome/detect/local_points.hpp"

namespace dome::detect {

// The 196 orientations in the cloud frame: camera_rotation * table[i].
std::vector<Eigen::Matrix3d> dome_orientations(const Eigen::Matrix3d& camera_rotation);

// Radius around a sample that holds every point the hand can touch.
double hand_reach(const HandGeometry& hand);

// The pose of orientation `R` at cloud point `sample_index`, pushed forward
// until contact; false if the fingers collide before reaching the point or
// nothing lies between them. `nbh` is the neighbourhood within hand_reach.
bool pushed_grasp(const ProcessedCloud& cloud, int sample_index, const std::vector<int>& nbh,
                  const Eigen::Matrix3d& R, const DetectorConfig& cfg, Grasp& out);

// The same as pushed_grasp (identical results, tested) on the sample's
// neighbourhood in structure-of-arrays form, gathered once per sample and
// scanned with the SIMD hand-frame tests of detect/hand_search.hpp: what the
// pipeline runs, the plain version being the reference.
struct QdScratch {
  LocalPoints local;
  std::vector<float> x, y;
  std::vector<int> inside;
};
// Gathers the neighbourhood of `sample_index` (within hand_reach) into s.local.
void gather_for_push(const ProcessedCloud& cloud, int sample_index, const HandGeometry& hand,
                     QdScratch& s);
// contacts = false skips the antipodal contact counts (left/right_viable
// stay 0), which are the only part that reads the normals.
bool pushed_grasp_local(const ProcessedCloud& cloud, int sample_index, const Eigen::Matrix3d& R,
                        const DetectorConfig& cfg, QdScratch& s, Grasp& out, bool contacts = true);

// Labels (or, with no trained proposal net, scores) every orientation at a
// sample: score = the antipodal score of the pushed grasp (0..1), -1 where
// no grasp exists (fingers blocked or nothing between them).
// Also the labeller of training data for the proposal net (issue 6).
std::vector<float> antipodal_orientation_scores(const ProcessedCloud& cloud, int sample_index,
                                                const std::vector<Eigen::Matrix3d>& orientations,
                                                const DetectorConfig& cfg);

// Indices of the k best scores (ties: lower index first).
std::vector<int> top_k(const float* scores, int n, int k);

}  // namespace dome::detect
