// Files around the grasp-image encoders: hand frames from JSON (shaped like
// the GPD fixtures' frames.json), GPD-format raw 8-bit images, a PNG grid of
// the channels, and point clouds from PCD files.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dome/encoders/geometry.hpp"

namespace dome {

// Reads hand frames: either {"candidates": [...]} or a bare array; per entry
// `sample` [3], `orientation` (3 rows of 3, columns approach/binormal/axis),
// `bottom`, `top`, `center`. Throws dome::Error naming the file and entry.
std::vector<HandFrame> read_frames_json(const std::string& path);

// Images one after another, cv::Mat data (HWC), no header: GPD's layout.
void write_gpd_images(const std::string& path, const std::vector<cv::Mat>& images);
// The inverse, for `count` images of size x size x channels.
std::vector<cv::Mat> read_gpd_images(const std::string& path, int channels, int size = 60);

// One row per image (at most max_rows), one tile per channel, tiles scaled by
// `scale`, separated by grey lines: what the network sees.
cv::Mat channel_grid(const std::vector<cv::Mat>& images, int max_rows = 8, int scale = 2);
void write_png(const std::string& path, const cv::Mat& image);

struct LoadedCloud {
  pcl::PointCloud<pcl::PointNormal> cloud;
  bool had_normals = false;  // false: normals were estimated here
};

// Loads a PCD. With normal_x/normal_y/normal_z fields the normals are used as
// they are; otherwise they are estimated with PCL (NormalEstimationOMP,
// radius `normals_radius`, GPD's default 0.03) and flipped toward `camera`.
LoadedCloud load_pcd_with_normals(const std::string& path, const Eigen::Vector3d& camera,
                                  double normals_radius = 0.03, int threads = 1);

}  // namespace dome
