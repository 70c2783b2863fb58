#include "dome/detect/render.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dome/engine/error.hpp"

namespace dome::detect {

RenderCamera fit_camera(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& position,
                        const Eigen::Matrix3d& rotation, int width, int height) {
  RenderCamera cam;
  cam.width = width;
  cam.height = height;
  cam.pose.linear() = rotation;
  cam.pose.translation() = position;
  const Eigen::Isometry3d inv = cam.pose.inverse();
  // Centre the view on the points' mean direction by shifting the principal
  // point, and pick the focal length that fits their angular extent.
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (const auto& p : points) {
    const Eigen::Vector3d c = inv * p.cast<double>();
    if (c.z() <= 1e-6) continue;
    lo_x = std::min(lo_x, c.x() / c.z());
    hi_x = std::max(hi_x, c.x() / c.z());
    lo_y = std::min(lo_y, c.y() / c.z());
    hi_y = std::max(hi_y, c.y() / c.z());
  }
  if (lo_x > hi_x) return cam;  // nothing in front: keep the defaults
  const double span_x = std::max(hi_x - lo_x, 1e-3), span_y = std::max(hi_y - lo_y, 1e-3);
  const double f = 0.8 * std::min(width / span_x, height / span_y);
  cam.fx = cam.fy = f;
  cam.cx = width / 2.0 - f * (lo_x + hi_x) / 2;
  cam.cy = height / 2.0 - f * (lo_y + hi_y) / 2;
  return cam;
}

namespace {

bool project(const RenderCamera& cam, const Eigen::Isometry3d& inv, const Eigen::Vector3d& p,
             cv::Point2d& px, double& depth) {
  const Eigen::Vector3d c = inv * p;
  if (c.z() <= 1e-6) return false;
  px = {cam.fx * c.x() / c.z() + cam.cx, cam.fy * c.y() / c.z() + cam.cy};
  depth = c.z();
  return true;
}

cv::Scalar score_colour(double s) {
  s = std::clamp(s, 0.0, 1.0);
  // BGR: red (0) -> yellow (0.5) -> green (1).
  return s < 0.5 ? cv::Scalar(0, 255 * 2 * s, 255) : cv::Scalar(0, 255, 255 * (1 - 2 * (s - 0.5)));
}

}  // namespace

cv::Mat render_detection(const ProcessedCloud& cloud, const std::vector<Grasp>& grasps,
                         const HandGeometry& hand, const RenderCamera& cam, int max_grasps) {
  cv::Mat img(cam.height, cam.width, CV_8UC3, cv::Scalar(40, 30, 30));
  const Eigen::Isometry3d inv = cam.pose.inverse();
  const Eigen::Vector3d view = cam.pose.linear().col(2);
  struct Px {
    cv::Point2d p;
    double depth;
    size_t i;
  };
  std::vector<Px> px;
  px.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    Px q{{}, 0, i};
    if (project(cam, inv, cloud.points[i].cast<double>(), q.p, q.depth)) px.push_back(q);
  }
  // Far to near, so near points overwrite far ones (a painter's z-buffer).
  std::sort(px.begin(), px.end(), [](const Px& a, const Px& b) { return a.depth > b.depth; });
  double dmin = 1e9, dmax = -1e9;
  for (const auto& q : px) dmin = std::min(dmin, q.depth), dmax = std::max(dmax, q.depth);
  const int radius = std::max(
      1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(cam.width) * cam.height /
                                                std::max<size_t>(1, px.size())))));
  for (const auto& q : px) {
    // Lambert shading from the camera plus a blue-to-warm depth tint.
    const double shade = 0.35 + 0.65 * std::fabs(cloud.normals[q.i].cast<double>().dot(view));
    const double t = dmax > dmin ? (q.depth - dmin) / (dmax - dmin) : 0.5;
    const cv::Scalar c(shade * (120 + 120 * t), shade * 200, shade * (240 - 120 * t));
    cv::circle(
        img, cv::Point(static_cast<int>(std::lround(q.p.x)), static_cast<int>(std::lround(q.p.y))),
        std::min(radius, 4), c, cv::FILLED, cv::LINE_8);
  }
  const int n = std::min<int>(max_grasps, static_cast<int>(grasps.size()));
  const double fw = hand.finger_width, half_in = (hand.hand_outer_diameter - 2 * fw) / 2;
  // Grasps far below the best one would only clutter the picture.
  const double floor_score = grasps.empty() ? 0 : 0.5 * grasps[0].score;
  for (int k = n - 1; k >= 0; --k) {
    const Grasp& g = grasps[static_cast<size_t>(k)];
    if (k > 0 && g.score < floor_score) continue;
    const cv::Scalar colour = k == 0 ? cv::Scalar(80, 255, 80) : score_colour(g.score) * 0.8;
    const int thick = k == 0 ? 3 : 1;
    auto P = [&](double x, double y) -> Eigen::Vector3d {
      return g.hand.rotation * Eigen::Vector3d(x, y, 0) + g.hand.sample;
    };
    const double b = g.hand.bottom, t = g.hand.top, c = g.hand.center, yl = c - half_in - fw / 2,
                 yr = c + half_in + fw / 2;
    const std::pair<Eigen::Vector3d, Eigen::Vector3d> segs[] = {{P(b, yl), P(b, yr)},
                                                                {P(b, yl), P(t, yl)},
                                                                {P(b, yr), P(t, yr)},
                                                                {P(b - 0.04, c), P(b, c)}};
    for (const auto& [a, e] : segs) {
      cv::Point2d pa, pe;
      double da, de;
      if (!project(cam, inv, a, pa, da) || !project(cam, inv, e, pe, de)) continue;
      cv::line(img, pa, pe, colour, thick, cv::LINE_AA);
    }
  }
  cv::putText(img, std::to_string(grasps.size()) + " grasps (best in green)", {10, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  return img;
}

void write_png(const cv::Mat& image, const std::string& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw Error("cannot write PNG '" + path + "': " + e.what());
  }
  if (!ok) throw Error("cannot write PNG '" + path + "'");
}

}  // namespace dome::detect
