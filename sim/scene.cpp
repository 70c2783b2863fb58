#include "dome/sim/scene.hpp"

#include <cmath>
#include <random>

#include "dome/engine/error.hpp"

namespace dome::sim {

TriangleMesh TabletopScene::combined() const {
  TriangleMesh m = table;
  for (const auto& o : objects) m.append(o.mesh);
  return m;
}

Eigen::AlignedBox3d TabletopScene::workspace() const {
  const Eigen::AlignedBox3f b = table.bounds();
  return Eigen::AlignedBox3d(Eigen::Vector3d(b.min().x(), b.min().y(), -0.01),
                             Eigen::Vector3d(b.max().x(), b.max().y(), 0.3));
}

TabletopScene make_tabletop_scene(const TabletopOptions& o) {
  if (o.num_objects < 0 || o.num_objects > 64) throw Error("scene: num_objects must be in 0..64");
  if (!(o.min_extent > 0 && o.max_extent >= o.min_extent))
    throw Error("scene: need 0 < min_extent <= max_extent");
  if (!(o.table_size > 0 && o.placement_radius >= 0 && o.camera_distance > 0))
    throw Error("scene: table_size and camera_distance must be positive");
  TabletopScene scene;
  scene.table = make_plane(o.table_size, o.table_size);

  // Raw 64-bit draws: identical scenes with every standard library.
  std::mt19937_64 rng(o.seed);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0));
  };
  std::vector<std::pair<Eigen::Vector2d, double>> placed;  // centre, footprint radius
  const char* kinds[] = {"box", "cylinder", "sphere"};
  for (int i = 0; i < o.num_objects; ++i) {
    SceneObject obj;
    obj.kind = kinds[i % 3];
    const double a = uniform(o.min_extent, o.max_extent);
    double footprint = 0;
    if (obj.kind == "box") {
      obj.dimensions = {a, uniform(o.min_extent, o.max_extent),
                        uniform(o.min_extent, 2 * o.max_extent)};
      obj.mesh = make_box(obj.dimensions);
      footprint = 0.5 * std::hypot(obj.dimensions.x(), obj.dimensions.y());
    } else if (obj.kind == "cylinder") {
      obj.dimensions = {a, a, uniform(o.min_extent * 1.5, 2 * o.max_extent)};
      obj.mesh = make_cylinder(a / 2, obj.dimensions.z());
      footprint = a / 2;
    } else {
      obj.dimensions = Eigen::Vector3d::Constant(a);
      obj.mesh = make_sphere(a / 2);
      footprint = a / 2;
    }
    // Rejection sampling of a free spot (a few cm between objects so that a
    // finger fits between them).
    Eigen::Vector2d c;
    bool ok = false;
    for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
      const double r = o.placement_radius * std::sqrt(uniform(0, 1)), phi = uniform(0, 2 * M_PI);
      c = {r * std::cos(phi), r * std::sin(phi)};
      ok = true;
      for (const auto& [pc, pr] : placed)
        if ((pc - c).norm() < pr + footprint + 0.03) ok = false;
    }
    if (!ok) continue;  // the table is full
    placed.emplace_back(c, footprint);
    const double yaw = uniform(0, M_PI);
    obj.pose = Eigen::Translation3d(c.x(), c.y(), obj.dimensions.z() / 2) *
               Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    obj.mesh.transform(obj.pose);
    scene.objects.push_back(std::move(obj));
  }

  const double el = o.camera_elevation_deg * M_PI / 180.0, az = uniform(-0.4, 0.4) - M_PI / 2;
  const Eigen::Vector3d eye(o.camera_distance * std::cos(el) * std::cos(az),
                            o.camera_distance * std::cos(el) * std::sin(az),
                            o.camera_distance * std::sin(el));
  scene.camera.intrinsics = o.intrinsics;
  scene.camera.pose = DepthCamera::look_at(eye, Eigen::Vector3d(0, 0, 0.03));
  scene.camera.noise.seed = o.seed;
  return scene;
}

}  // namespace dome::sim
