// Synthetic clouds and hand frames for tests and benchmarks: cylinders and a
// table plane with exact normals (toward a camera at the origin), and hand
// frames that approach surface points against their normals.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "dome/encoders/geometry.hpp"

namespace dome {

struct SyntheticScene {
  Eigen::Matrix3Xf points, normals;
};

// About `points` points: a table plane at z = 0.6 (camera frame, camera at
// the origin looking along +z) and `objects` upright cylinders standing on it.
SyntheticScene synthetic_scene(int points, int objects, uint32_t seed);

// `count` frames at random scene points: approach = -normal (into the
// surface), random roll about it, bottom/top/center like GPD's candidates.
std::vector<HandFrame> synthetic_frames(const SyntheticScene& scene, int count, uint32_t seed);

}  // namespace dome
