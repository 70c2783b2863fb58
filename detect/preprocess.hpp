// Preprocessing with PCL, in GPD's order: NaN removal and workspace crop,
// voxel grid, optional statistical outlier removal, normals estimated over
// normals_radius (detect/normals.hpp: the same plane fit as PCL's
// NormalEstimationOMP, multi-threaded, on a grid instead of a kd-tree) and
// flipped toward the nearest camera.
#pragma once

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/timings.hpp"

namespace dome::detect {

// Stages recorded in `timings`: "workspace" (NaN removal and crop), "voxelize", "outliers",
// "normals". Throws dome::Error if no point is left after cropping.
ProcessedCloud preprocess(const InputCloud& input, const DetectorConfig& config, Timings& timings,
                          const ProgressFn& progress = {});

}  // namespace dome::detect
