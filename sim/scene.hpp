// Synthetic tabletop scenes: a table plane and a few boxes, cylinders and
// spheres standing on it, seen by a simulated depth camera. World frame: z up,
// the table top is the plane z = 0 centred on the origin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dome/sim/depth_camera.hpp"
#include "dome/sim/mesh.hpp"

namespace dome::sim {

struct SceneObject {
  std::string kind;            // "box", "cylinder", "sphere"
  Eigen::Vector3d dimensions;  // box: edges; cylinder: 2r, 2r, height; sphere: 2r x3
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // object centre in the world
  TriangleMesh mesh;                                       // in world coordinates
};

struct TabletopOptions {
  uint64_t seed = 1;
  int num_objects = 5;
  double table_size = 0.8;         // square table edge (m)
  double placement_radius = 0.18;  // objects lie within this distance of the table centre
  // Object sizes: the part to grasp stays within the default gripper's
  // 8.5 cm aperture, like the thesis' 1-7 cm objects.
  double min_extent = 0.03, max_extent = 0.07;
  double camera_distance = 0.7, camera_elevation_deg = 55;  // camera on a sphere around the centre
  CameraIntrinsics intrinsics = CameraIntrinsics::from_fov(320, 240, 58);
};

struct TabletopScene {
  TriangleMesh table;
  std::vector<SceneObject> objects;
  DepthCamera camera;
  TriangleMesh combined() const;  // table + objects, for ray casting
  // The workspace box used for detection: the table area up to 0.3 m above it.
  Eigen::AlignedBox3d workspace() const;
};

// Deterministic for a given seed; objects never overlap.
TabletopScene make_tabletop_scene(const TabletopOptions& options);

}  // namespace dome::sim
