#include "dome/encoders/synthetic_scene.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "dome/engine/error.hpp"

namespace dome {

SyntheticScene synthetic_scene(int points, int objects, uint32_t seed) {
  if (points < 1 || objects < 0) throw Error("synthetic scene: need points >= 1, objects >= 0");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  struct Cyl {
    double x, y, r, h;
  };
  std::vector<Cyl> cyl;
  for (int o = 0; o < objects; ++o)
    cyl.push_back(
        {-0.25 + 0.5 * u(rng), -0.2 + 0.4 * u(rng), 0.02 + 0.03 * u(rng), 0.05 + 0.1 * u(rng)});
  // Split the points by area: table 0.6 x 0.5 m, each cylinder's side.
  double area = 0.6 * 0.5;
  for (const Cyl& c : cyl) area += 2 * M_PI * c.r * c.h;
  SyntheticScene s;
  s.points.resize(3, points);
  s.normals.resize(3, points);
  const double table_z = 0.6;
  for (int i = 0; i < points; ++i) {
    double pick = u(rng) * area;
    Eigen::Vector3d p, n;
    if (pick < 0.3 || cyl.empty()) {
      p = Eigen::Vector3d(-0.3 + 0.6 * u(rng), -0.25 + 0.5 * u(rng), table_z);
      n = Eigen::Vector3d(0, 0, -1);
    } else {
      pick -= 0.3;
      size_t k = 0;
      while (k + 1 < cyl.size() && pick > 2 * M_PI * cyl[k].r * cyl[k].h)
        pick -= 2 * M_PI * cyl[k].r * cyl[k].h, ++k;
      const Cyl& c = cyl[k];
      const double a = 2 * M_PI * u(rng);
      n = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      p = Eigen::Vector3d(c.x, c.y, table_z - c.h * u(rng)) + c.r * n;
      // Toward the camera at the origin.
      if (n.dot(p) > 0) n = -n;
    }
    s.points.col(i) = p.cast<float>();
    s.normals.col(i) = n.cast<float>();
  }
  return s;
}

std::vector<HandFrame> synthetic_frames(const SyntheticScene& scene, int count, uint32_t seed) {
  if (scene.points.cols() == 0) throw Error("synthetic frames: empty scene");
  std::mt19937 rng(seed);
  std::uniform_int_distribution<Eigen::Index> pick(0, scene.points.cols() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<HandFrame> frames;
  for (int i = 0; i < count; ++i) {
    const Eigen::Index k = pick(rng);
    HandFrame f;
    f.sample = scene.points.col(k).cast<double>();
    const Eigen::Vector3d approach = -scene.normals.col(k).cast<double>().normalized();
    Eigen::Vector3d any =
        std::fabs(approach.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    Eigen::Vector3d binormal = approach.cross(any).normalized();
    const double roll = 2 * M_PI * u(rng);
    binormal = Eigen::AngleAxisd(roll, approach) * binormal;
    f.rotation.col(0) = approach;
    f.rotation.col(1) = binormal;
    f.rotation.col(2) = approach.cross(binormal);
    const double bite = 0.01 + 0.005 * std::floor(u(rng) * 6);
    f.top = bite;
    f.bottom = bite - 0.06;
    f.center = -0.05 + 0.11 * std::floor(u(rng) * 10) / 9.0;
    frames.push_back(f);
  }
  return frames;
}

}  // namespace dome
