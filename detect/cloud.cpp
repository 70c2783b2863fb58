#include "dome/detect/cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <fstream>

#include "dome/detect/cloud_header.hpp"
#include "dome/detect/grid_index.hpp"
#include "dome/engine/error.hpp"

namespace dome::detect {

namespace {

bool ends_with(std::string s, const std::string& suffix) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool has_field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return true;
  return false;
}

}  // namespace

InputCloud load_cloud(const std::string& path) {
  if (!std::ifstream(path).good()) throw Error("cannot open point cloud '" + path + "'");
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  // PCL prints its own parse errors to stderr; we add the file name to ours.
  if (ends_with(path, ".pcd")) {
    check_pcd_header(path);
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else if (ends_with(path, ".ply")) {
    check_ply_header(path);
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  } else {
    throw Error("point cloud '" + path + "': unsupported extension (expected .pcd or .ply)");
  }
  if (rc < 0) throw Error("point cloud '" + path + "': PCL could not parse the file");
  if (!has_field(blob, "x") || !has_field(blob, "y") || !has_field(blob, "z"))
    throw Error("point cloud '" + path + "': no x/y/z fields");
  InputCloud in;
  in.source = path;
  in.has_normals =
      has_field(blob, "normal_x") && has_field(blob, "normal_y") && has_field(blob, "normal_z");
  if (in.has_normals) {
    // PCL warns about every PointNormal field the file lacks; curvature is
    // the usual one: alias it to normal_x and clear it afterwards.
    if (!has_field(blob, "curvature"))
      for (const auto& f : blob.fields)
        if (f.name == "normal_x") {
          pcl::PCLPointField c = f;
          c.name = "curvature";
          blob.fields.push_back(c);
          break;
        }
    pcl::fromPCLPointCloud2(blob, in.cloud);
    for (auto& p : in.cloud.points) p.curvature = 0.f;
  } else {
    // Through PointXYZ: converting straight to PointNormal makes PCL print a
    // warning for every missing normal field.
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::fromPCLPointCloud2(blob, xyz);
    in.cloud.points.resize(xyz.size());
    for (size_t i = 0; i < xyz.size(); ++i) {
      auto& p = in.cloud.points[i];
      p.x = xyz.points[i].x, p.y = xyz.points[i].y, p.z = xyz.points[i].z;
      p.normal_x = p.normal_y = p.normal_z = p.curvature = 0.f;
    }
    in.cloud.width = xyz.width;
    in.cloud.height = xyz.height;
    in.cloud.is_dense = xyz.is_dense;
  }
  if (in.cloud.empty()) throw Error("point cloud '" + path + "' has no points");
  return in;
}

struct ProcessedCloud::Index {
  GridIndex grid;
};

void ProcessedCloud::build_index() {
  auto idx = std::make_shared<Index>();
  // 1 cm cells: a hand-sized query (0.11 m) reads ~500 contiguous runs, a
  // local-frame query (0.01 m) nine.
  idx->grid = GridIndex(points, 0.01);
  index = idx;
}

const GridIndex* ProcessedCloud::grid() const { return index ? &index->grid : nullptr; }

void ProcessedCloud::radius_search(const Eigen::Vector3f& p, double radius,
                                   std::vector<int>& indices,
                                   std::vector<float>& sq_distances) const {
  indices.clear();
  sq_distances.clear();
  if (!index || points.empty()) return;
  index->grid.radius_search(p, radius, indices, sq_distances);
}

ProcessedCloud make_processed(std::vector<Eigen::Vector3f> points,
                              std::vector<Eigen::Vector3f> normals,
                              std::vector<Eigen::Vector3d> cameras) {
  if (points.size() != normals.size())
    throw Error("processed cloud: points and normals differ in count");
  ProcessedCloud c;
  c.points = std::move(points);
  c.normals = std::move(normals);
  c.cameras = std::move(cameras);
  c.build_index();
  return c;
}

}  // namespace dome::detect
