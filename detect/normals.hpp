// Surface normals by local plane fits: for every point, the eigenvector of
// the smallest eigenvalue of the covariance of its neighbours within
// `radius` (what PCL's NormalEstimation computes), found with a uniform grid
// of cell size `radius` (27 cells per query) instead of a kd-tree: the
// points are sorted by cell once, so each query reads contiguous memory.
// Orientation is left to the caller (flip toward the camera).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dome/engine/thread_pool.hpp"

namespace dome::detect {

// Unit normals, or NaN where fewer than 3 neighbours exist. Identical for
// every thread count.
std::vector<Eigen::Vector3f> estimate_normals(const std::vector<Eigen::Vector3f>& points,
                                              double radius, ThreadPool& pool);

}  // namespace dome::detect
