// A simulated depth camera: a pinhole camera whose pixels are ray cast
// against a triangle mesh (Embree 3), producing an organized point cloud with
// the true surface normals and the triangle each pixel saw. Optional sensor
// effects (depth noise growing with distance, quantisation, dropped points at
// grazing angles) make the views realistic for training data (issue 6).
//
// Camera frame (as a depth sensor's optical frame): x right, y down, z the
// viewing direction. `pose` maps camera coordinates to world coordinates.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "dome/sim/mesh.hpp"

namespace dome::sim {

struct CameraIntrinsics {
  int width = 320;
  int height = 240;
  double fx = 300, fy = 300, cx = 159.5, cy = 119.5;
  // Square pixels and a centred principal point for a horizontal field of view.
  static CameraIntrinsics from_fov(int width, int height, double horizontal_fov_deg);
  void validate() const;  // throws dome::Error
};

struct DepthNoise {
  double sigma_at_1m = 0;         // std dev of depth noise at 1 m; scales with depth^2
  double quantization = 0;        // depth step in metres at 1 m, scaled with depth^2 (0: none)
  double max_incidence_deg = 90;  // pixels seeing the surface more obliquely are dropped
  double min_range = 0.05, max_range = 10.0;
  uint64_t seed = 1;
};

struct DepthCamera {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // camera -> world
  DepthNoise noise;

  Eigen::Vector3d position() const { return pose.translation(); }
  // Camera placed at `eye` looking at `target`; `up` is the world's up
  // direction (the image's -y points along it as far as possible).
  static Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                   const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());
  // Pixel (u, v) of a world point; false if behind the camera.
  bool project(const Eigen::Vector3d& world, Eigen::Vector2d& pixel) const;
};

// One rendered view. cloud is organized (width x height), in world
// coordinates; pixels without a hit are NaN. Normals are the hit triangles'
// outward normals (unit, facing the camera); back-face hits give no return.
struct DepthView {
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::vector<int> triangle;  // per pixel: hit triangle index or -1
  std::vector<float> depth;   // per pixel: z in the camera frame (metres) or 0
  size_t valid_points() const;
};

// A mesh prepared for ray casting. Building it costs a BVH build; casting is
// thread safe (render may be called from several threads at once).
class RayCaster {
 public:
  explicit RayCaster(const TriangleMesh& mesh);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Distance along the unit direction to the first hit (or +inf), and the
  // triangle hit (or -1).
  double cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
              int* triangle = nullptr) const;
  // threads <= 0: all hardware threads.
  DepthView render(const DepthCamera& camera, int threads = 1) const;

  const TriangleMesh& mesh() const { return mesh_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TriangleMesh mesh_;
};

}  // namespace dome::sim
