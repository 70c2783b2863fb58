// Point clouds as the detector sees them: PCL PointNormal clouds (xyz and,
// when the file has them, normals), loaded from PCD or PLY.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace dome::detect {

class GridIndex;

using Cloud = pcl::PointCloud<pcl::PointNormal>;

struct InputCloud {
  Cloud cloud;               // may be organized (height > 1) and contain NaNs
  bool has_normals = false;  // the file had normal_x/y/z
  std::string source;        // file name, for messages
};

// Loads a .pcd or .ply file (by extension; xyz required, normals optional,
// organized clouds kept organized). Throws dome::Error naming the file if it
// is missing, unreadable, empty or lacks x/y/z.
InputCloud load_cloud(const std::string& path);

// The preprocessed cloud: finite points with unit normals oriented toward
// the camera(s), plus a grid index for radius searches (immutable, so
// thread safe for concurrent queries).
struct ProcessedCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3d> cameras;
  size_t size() const { return points.size(); }
  // Indices of points within `radius` of `p` (in no particular but a
  // deterministic order).
  void radius_search(const Eigen::Vector3f& p, double radius, std::vector<int>& indices,
                     std::vector<float>& sq_distances) const;
  void build_index();  // after points change
  // The grid behind radius_search (null before build_index()).
  const GridIndex* grid() const;

  struct Index;
  std::shared_ptr<const Index> index;
};

// Builds a ProcessedCloud from points and normals (no preprocessing); for
// tests and for clouds preprocessed elsewhere.
ProcessedCloud make_processed(std::vector<Eigen::Vector3f> points,
                              std::vector<Eigen::Vector3f> normals,
                              std::vector<Eigen::Vector3d> cameras);

}  // namespace dome::detect
