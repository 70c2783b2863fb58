// The 196 hand orientations of the quarter-dome proposal net (SPEC section 6).
//
// Construction (deterministic, fixed for every weight file of version 1):
//  * 49 approach directions d_i, i = 0..48, on a Fibonacci lattice over the
//    half dome of directions pointing away from the camera (camera frame,
//    +z = viewing direction): z_i = 1 - (i + 0.5) / 49, which spaces the
//    directions evenly in area (z is uniform on a hemisphere);
//    phi_i = i * pi * (3 - sqrt(5)) (the golden angle); d_i = (sqrt(1 - z_i^2)
//    cos phi_i, sqrt(1 - z_i^2) sin phi_i, z_i).
//  * For each direction a base closing direction b0: the camera's y axis made
//    orthogonal to d_i (Gram-Schmidt), normalised. It is never degenerate:
//    z_i >= 0.0102 keeps d_i away from the y axis.
//  * 4 rotations about the approach, theta_r = r * 45 degrees, r = 0..3:
//    binormal = cos(theta) b0 + sin(theta) (d_i x b0), axis = approach x binormal.
//    A parallel gripper is symmetric under 180 degrees, so 0..135 covers all.
//  * index = 4 * i + r. The rotation matrix has columns approach, binormal,
//    axis (GPD's hand frame), expressed in the camera frame.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace dome::models {

constexpr int kDomeDirections = 49;
constexpr int kDomeRotations = 4;
constexpr int kDomeOrientations = kDomeDirections * kDomeRotations;

// Columns: approach, binormal, axis. Size kDomeOrientations.
const std::vector<Eigen::Matrix3f>& quarter_dome_orientations();

// The table flattened row-major per matrix: 196 x 3 x 3 floats, the layout
// stored in proposal-net weight files under the tensor name "orientations".
std::vector<float> quarter_dome_table_flat();

}  // namespace dome::models
