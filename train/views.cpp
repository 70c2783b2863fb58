#include "dome/train/views.hpp"

#include <cmath>
#include <random>

#include "dome/engine/error.hpp"

namespace dome::train {

void ViewParams::validate() const {
  if (!(distance > 0.1 && distance < 5)) throw Error("views: distance must be in (0.1, 5) m");
  if (!(sigma_at_1m >= 0 && quantization_at_1m >= 0))
    throw Error("views: noise and quantisation must be >= 0");
  if (!(max_incidence_deg > 0 && max_incidence_deg <= 90))
    throw Error("views: max_incidence_deg must be in (0, 90]");
  if (!(min_elevation_deg >= 0 && min_elevation_deg < 90))
    throw Error("views: min_elevation_deg must be in [0, 90)");
}

namespace {

double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

sim::MeshObject pose_object(const sim::MeshObject& object, const ViewParams& p, uint64_t seed,
                            std::optional<double>* table_z) {
  std::mt19937_64 rng(seed * 0x2545F4914F6CDD1Dull + 0x706f7365ull);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  sim::MeshObject out = object;
  if (p.table) {
    // Upright, random yaw, resting on z = 0.
    pose.linear() =
        Eigen::AngleAxisd(2 * M_PI * unit(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (auto& m : out.components) m.transform(pose);
    const double lift = -out.bounds().min().z();
    for (auto& m : out.components) m.transform(Eigen::Isometry3d(Eigen::Translation3d(0, 0, lift)));
    if (table_z) *table_z = 0.0;
  } else {
    const double u1 = unit(rng), u2 = 2 * M_PI * unit(rng), u3 = 2 * M_PI * unit(rng);
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    pose.linear() =
        Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3))
            .toRotationMatrix();
    for (auto& m : out.components) m.transform(pose);
    if (table_z) table_z->reset();
  }
  return out;
}

SimulatedView render_view(const sim::MeshObject& object, const ViewParams& p, uint64_t seed,
                          int view_index) {
  p.validate();
  SimulatedView v;
  v.object = pose_object(object, p, seed, &v.table_z);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x76696577ull +
                      static_cast<uint64_t>(view_index) * 7919);
  // A direction uniform on the sphere (or on the cap above min elevation).
  const double zmin = p.table ? std::sin(p.min_elevation_deg * M_PI / 180.0) : -1.0;
  const double z = zmin + (1 - zmin) * unit(rng), phi = 2 * M_PI * unit(rng);
  const Eigen::Vector3d dir(std::sqrt(1 - z * z) * std::cos(phi),
                            std::sqrt(1 - z * z) * std::sin(phi), z);
  const Eigen::Vector3d target = v.object.bounds().center().cast<double>();
  const Eigen::Vector3d eye = target + p.distance * dir;
  // "Up" for the image: world z, unless the camera looks nearly along it.
  const Eigen::Vector3d up =
      std::fabs(z) > 0.99 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  v.camera.pose = sim::DepthCamera::look_at(eye, target, up);
  v.camera.intrinsics = sim::CameraIntrinsics::from_fov(p.width, p.height, p.horizontal_fov_deg);
  v.camera.noise.sigma_at_1m = p.sigma_at_1m;
  v.camera.noise.quantization = p.quantization_at_1m;
  v.camera.noise.max_incidence_deg = p.max_incidence_deg;
  v.camera.noise.seed = seed * 1000003ull + static_cast<uint64_t>(view_index);

  sim::TriangleMesh scene = v.object.combined();
  const size_t object_triangles = scene.triangles.size();
  if (v.table_z) {
    sim::TriangleMesh table = sim::make_plane(1.0, 1.0);
    table.transform(Eigen::Isometry3d(Eigen::Translation3d(target.x(), target.y(), *v.table_z)));
    scene.append(table);
  }
  sim::RayCaster caster(scene);
  sim::DepthView dv = caster.render(v.camera, 1);
  for (int t : dv.triangle)
    v.rendered_points += t >= 0 && static_cast<size_t>(t) < object_triangles;
  v.input.cloud = std::move(dv.cloud);
  v.input.has_normals = false;
  v.input.source =
      v.object.family + " seed " + std::to_string(seed) + " view " + std::to_string(view_index);
  return v;
}

detect::DetectorConfig view_config(const SimulatedView& v, detect::DetectorConfig c) {
  c.camera_positions = {v.camera.position()};
  c.camera_rotation = v.camera.pose.linear();
  const Eigen::AlignedBox3f b = v.object.bounds();
  const double m = 0.1;
  c.workspace.v[0] = b.min().x() - m, c.workspace.v[1] = b.max().x() + m;
  c.workspace.v[2] = b.min().y() - m, c.workspace.v[3] = b.max().y() + m;
  c.workspace.v[4] = b.min().z() - m, c.workspace.v[5] = b.max().z() + m;
  if (v.table_z) c.workspace.v[4] = *v.table_z - 0.005;
  c.workspace_grasps = c.workspace;
  return c;
}

}  // namespace dome::train
