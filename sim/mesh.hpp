// Triangle meshes made by Dome's own code: the primitives of the synthetic
// scenes (`dome demo`) and of the training-data generator (issue 6).
// Triangles are wound counter-clockwise seen from outside, so face normals
// (v1 - v0) x (v2 - v0) point outward; every primitive is closed (watertight)
// except the plane.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace dome::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;

  size_t num_triangles() const { return triangles.size(); }
  // Appends another mesh (its indices are shifted).
  void append(const TriangleMesh& other);
  // Applies a rigid transform to the vertices.
  void transform(const Eigen::Isometry3d& pose);
  // Unit outward normal of triangle t.
  Eigen::Vector3f face_normal(size_t t) const;
  // Axis-aligned bounds; (0,0,0) twice for an empty mesh.
  Eigen::AlignedBox3f bounds() const;
  // Throws dome::Error for out-of-range indices, non-finite vertices or
  // degenerate (zero-area) triangles.
  void validate() const;
};

// All primitives are centred on the origin. Sizes are in metres.
// Box with edge lengths size.x, size.y, size.z.
TriangleMesh make_box(const Eigen::Vector3d& size);
// Cylinder of the given radius along z, from -height/2 to +height/2, with caps.
TriangleMesh make_cylinder(double radius, double height, int segments = 48);
// UV sphere.
TriangleMesh make_sphere(double radius, int rings = 24, int segments = 48);
// Axis-aligned ellipsoid with the given semi-axes (a UV sphere scaled).
TriangleMesh make_ellipsoid(const Eigen::Vector3d& semi_axes, int rings = 24, int segments = 48);
// Rectangle in the z = 0 plane facing +z, size_x by size_y (one-sided).
TriangleMesh make_plane(double size_x, double size_y);

}  // namespace dome::sim
