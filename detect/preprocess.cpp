#include "dome/detect/preprocess.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

#include <cmath>
#include <limits>

#include "dome/detect/normals.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome::detect {

namespace {

// The camera a point is seen from: the nearest one (GPD assigns each point to
// the camera that captured it; with positions only, the nearest is the best guess).
const Eigen::Vector3d& nearest_camera(const std::vector<Eigen::Vector3d>& cams,
                                      const Eigen::Vector3d& p) {
  size_t best = 0;
  for (size_t i = 1; i < cams.size(); ++i)
    if ((cams[i] - p).squaredNorm() < (cams[best] - p).squaredNorm()) best = i;
  return cams[best];
}

}  // namespace

namespace {

// GPD's orientation: toward the nearest camera. A point with too few
// neighbours for a plane fit gets the viewing direction as its normal rather
// than being dropped.
Eigen::Vector3f oriented_normal(Eigen::Vector3f n, const Eigen::Vector3f& pt,
                                const std::vector<Eigen::Vector3d>& cameras) {
  const Eigen::Vector3f to_cam = nearest_camera(cameras, pt.cast<double>()).cast<float>() - pt;
  if (!n.allFinite() || n.norm() < 1e-6f) n = to_cam.norm() > 0 ? to_cam : Eigen::Vector3f::UnitZ();
  n.normalize();
  if (n.dot(to_cam) < 0) n = -n;
  return n;
}

}  // namespace

void complete_normals(ProcessedCloud& cloud, const std::vector<uint8_t>& wanted,
                      const DetectorConfig& config, ThreadPool& pool) {
  const std::vector<Eigen::Vector3f> est = estimate_normals(
      cloud.points, config.normals_radius, pool, config.normals_subsample, &wanted);
  cloud.normals.assign(cloud.size(),
                       Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (size_t i = 0; i < cloud.size(); ++i)
    if (wanted[i]) cloud.normals[i] = oriented_normal(est[i], cloud.points[i], cloud.cameras);
}

ProcessedCloud preprocess(const InputCloud& input, const DetectorConfig& config, Timings& timings,
                          const ProgressFn& progress, bool defer_normals) {
  config.validate();
  const bool keep_normals = config.use_cloud_normals && input.has_normals;
  Cloud::Ptr cloud(new Cloud);
  {
    StageTimer t(timings, "workspace", progress);
    cloud->points.reserve(input.cloud.size());
    for (const auto& p : input.cloud.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      if (!config.workspace.contains(Eigen::Vector3d(p.x, p.y, p.z))) continue;
      if (keep_normals &&
          !(std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z)))
        continue;
      cloud->points.push_back(p);
    }
    cloud->width = static_cast<uint32_t>(cloud->size());
    cloud->height = 1;
    cloud->is_dense = true;
    if (cloud->empty())
      throw Error(
          "point cloud '" + input.source + "': no finite point inside the workspace " + "[" +
          std::to_string(config.workspace.v[0]) + ".." + std::to_string(config.workspace.v[1]) +
          ", " + std::to_string(config.workspace.v[2]) + ".." +
          std::to_string(config.workspace.v[3]) + ", " + std::to_string(config.workspace.v[4]) +
          ".." + std::to_string(config.workspace.v[5]) + "]");
  }
  if (config.voxelize) {
    StageTimer t(timings, "voxelize", progress);
    pcl::VoxelGrid<pcl::PointNormal> grid;
    grid.setInputCloud(cloud);
    const float v = static_cast<float>(config.voxel_size);
    grid.setLeafSize(v, v, v);
    Cloud::Ptr out(new Cloud);
    grid.filter(*out);
    cloud = out;
  }
  if (config.remove_outliers) {
    StageTimer t(timings, "outliers", progress);
    pcl::StatisticalOutlierRemoval<pcl::PointNormal> sor;
    sor.setInputCloud(cloud);
    sor.setMeanK(config.outlier_neighbors);
    sor.setStddevMulThresh(config.outlier_std_ratio);
    Cloud::Ptr out(new Cloud);
    sor.filter(*out);
    cloud = out;
    if (cloud->empty())
      throw Error("point cloud '" + input.source + "': outlier removal left no point");
  }

  ProcessedCloud out;
  out.cameras = config.camera_positions;
  out.points.reserve(cloud->size());
  for (const auto& p : cloud->points) out.points.emplace_back(p.x, p.y, p.z);
  if (!(defer_normals && !keep_normals)) {
    StageTimer t(timings, "normals", progress);
    std::vector<Eigen::Vector3f> est;
    if (!keep_normals) {
      ThreadPool pool(config.num_threads);
      est = estimate_normals(out.points, config.normals_radius, pool, config.normals_subsample);
    }
    out.normals.reserve(cloud->size());
    for (size_t i = 0; i < cloud->size(); ++i) {
      const auto& p = cloud->points[i];
      out.normals.push_back(oriented_normal(
          keep_normals ? Eigen::Vector3f(p.normal_x, p.normal_y, p.normal_z) : est[i],
          out.points[i], out.cameras));
    }
  }
  {
    StageTimer t(timings, "index", progress);
    out.build_index();
  }
  return out;
}

}  // namespace dome::detect
