// A picture of a detection: the cloud seen from the camera with the grasps
// drawn as grippers (base, two fingers, a stem behind the base), rendered
// headless with OpenCV. Best grasp drawn last (on top), in green; the rest
// coloured by score from red (0) to yellow-green (1).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dome/detect/cloud.hpp"
#include "dome/detect/grasp.hpp"

namespace dome::detect {

struct RenderCamera {
  int width = 640, height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  Eigen::Isometry3d pose =
      Eigen::Isometry3d::Identity();  // camera (x right, y down, z forward) -> cloud
};

// A pinhole camera at `position` with orientation `rotation` (columns: image
// right, image down, viewing direction) whose focal length frames all points.
RenderCamera fit_camera(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& position,
                        const Eigen::Matrix3d& rotation, int width = 640, int height = 480);

// max_grasps: draw at most this many (the best ones; those scoring below
// half the best are left out).
cv::Mat render_detection(const ProcessedCloud& cloud, const std::vector<Grasp>& grasps,
                         const HandGeometry& hand, const RenderCamera& camera, int max_grasps = 20);

// Writes the image as PNG; throws dome::Error if it cannot.
void write_png(const cv::Mat& image, const std::string& path);

}  // namespace dome::detect
