// Preprocessing with PCL, in GPD's order: NaN removal and workspace crop,
// voxel grid, optional statistical outlier removal, normals estimated over
// normals_radius (detect/normals.hpp: the same plane fit as PCL's
// NormalEstimationOMP, multi-threaded, on a grid instead of a kd-tree) and
// flipped toward the nearest camera.
#pragma once

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/timings.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome::detect {

// Stages recorded in `timings`: "workspace" (NaN removal and crop), "voxelize", "outliers",
// "normals". Throws dome::Error if no point is left after cropping.
// defer_normals: leave `normals` empty (when the file's normals are not
// used); complete_normals() computes them later for the points that need
// them (the quarter dome with networks needs them only near its grasps).
ProcessedCloud preprocess(const InputCloud& input, const DetectorConfig& config, Timings& timings,
                          const ProgressFn& progress = {}, bool defer_normals = false);

// Fills cloud.normals (resized to the cloud, NaN where not wanted) with the
// normals preprocess would have computed for the flagged points: the same
// plane fits over the whole cloud, the same orientation toward the nearest
// camera.
void complete_normals(ProcessedCloud& cloud, const std::vector<uint8_t>& wanted,
                      const DetectorConfig& config, ThreadPool& pool);

}  // namespace dome::detect
