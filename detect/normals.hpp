// Surface normals by local plane fits: for every point, the eigenvector of
// the smallest eigenvalue of the covariance of its neighbours within
// `radius` (what PCL's NormalEstimation computes), found with a uniform grid
// (detect/grid_index.hpp) instead of a kd-tree.
//
// subsample > 0: the neighbours are the centroids of the points in cells of
// that size, weighted by their point counts. Over a 3 cm radius the plane fit
// is the same to a fraction of a degree (tests/detect/normals_test.cpp) and
// several times cheaper: a 3 mm voxelized surface has ~300 points within 3 cm,
// 6 mm cells ~80. subsample = 0 fits over every point exactly like PCL.
// Orientation is left to the caller (flip toward the camera).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "dome/engine/thread_pool.hpp"

namespace dome::detect {

// Unit normals, or NaN where fewer than 3 neighbours exist. Identical for
// every thread count.
// wanted (optional, one flag per point): only the flagged points get a
// normal (the others stay NaN), each the same as without the mask; the
// neighbours still come from the whole cloud.
std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points,
                                              double radius, ThreadPool& pool, double subsample = 0,
                                              const std::vector<uint8_t>* wanted = nullptr);

}  // namespace dome::detect
