#include "dome/sim/mesh.hpp"

#include <cmath>
#include <string>

#include "dome/engine/error.hpp"

namespace dome::sim {

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

void TriangleMesh::transform(const Eigen::Isometry3d& pose) {
  const Eigen::Isometry3f p = pose.cast<float>();
  for (auto& v : vertices) v = p * v;
}

Eigen::Vector3f TriangleMesh::face_normal(size_t t) const {
  const auto& tri = triangles[t];
  const Eigen::Vector3f& a = vertices[static_cast<size_t>(tri[0])];
  const Eigen::Vector3f& b = vertices[static_cast<size_t>(tri[1])];
  const Eigen::Vector3f& c = vertices[static_cast<size_t>(tri[2])];
  return (b - a).cross(c - a).normalized();
}

Eigen::AlignedBox3f TriangleMesh::bounds() const {
  Eigen::AlignedBox3f box(Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero());
  if (vertices.empty()) return box;
  box = Eigen::AlignedBox3f(vertices[0], vertices[0]);
  for (const auto& v : vertices) box.extend(v);
  return box;
}

void TriangleMesh::validate() const {
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite())
      throw Error("mesh: vertex " + std::to_string(i) + " is not finite");
  const int n = static_cast<int>(vertices.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] < 0 || tri[k] >= n)
        throw Error("mesh: triangle " + std::to_string(t) + " indexes vertex " +
                    std::to_string(tri[k]) + " of " + std::to_string(n));
    const Eigen::Vector3f& a = vertices[static_cast<size_t>(tri[0])];
    const Eigen::Vector3f e = (vertices[static_cast<size_t>(tri[1])] - a)
                                  .cross(vertices[static_cast<size_t>(tri[2])] - a);
    if (!(e.norm() > 0)) throw Error("mesh: triangle " + std::to_string(t) + " is degenerate");
  }
}

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw Error(std::string("mesh: ") + what);
}

// Adds a quad a b c d (counter-clockwise seen from outside) as two triangles.
void quad(TriangleMesh& m, int a, int b, int c, int d) {
  m.triangles.emplace_back(a, b, c);
  m.triangles.emplace_back(a, c, d);
}

}  // namespace

TriangleMesh make_box(const Eigen::Vector3d& size) {
  require(size.allFinite() && size.minCoeff() > 0, "box sizes must be positive");
  TriangleMesh m;
  const Eigen::Vector3f h = (size / 2).cast<float>();
  // Vertex i has coordinate signs from its bits: x = bit 0, y = bit 1, z = bit 2.
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  quad(m, 0, 2, 3, 1);  // -z
  quad(m, 4, 5, 7, 6);  // +z
  quad(m, 0, 1, 5, 4);  // -y
  quad(m, 2, 6, 7, 3);  // +y
  quad(m, 0, 4, 6, 2);  // -x
  quad(m, 1, 3, 7, 5);  // +x
  return m;
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  require(radius > 0 && height > 0 && std::isfinite(radius) && std::isfinite(height),
          "cylinder radius and height must be positive");
  require(segments >= 3 && segments <= 100000, "cylinder segments must be in 3..100000");
  TriangleMesh m;
  const float h = static_cast<float>(height / 2);
  for (int s = 0; s < segments; ++s) {
    const double a = 2 * M_PI * s / segments;
    const float x = static_cast<float>(radius * std::cos(a)),
                y = static_cast<float>(radius * std::sin(a));
    m.vertices.emplace_back(x, y, -h);  // 2s
    m.vertices.emplace_back(x, y, h);   // 2s + 1
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, -h);
  m.vertices.emplace_back(0.f, 0.f, h);
  for (int s = 0; s < segments; ++s) {
    const int n = (s + 1) % segments;
    quad(m, 2 * s, 2 * n, 2 * n + 1, 2 * s + 1);
    m.triangles.emplace_back(bottom, 2 * n, 2 * s);
    m.triangles.emplace_back(bottom + 1, 2 * s + 1, 2 * n + 1);
  }
  return m;
}

TriangleMesh make_ellipsoid(const Eigen::Vector3d& semi_axes, int rings, int segments) {
  require(semi_axes.allFinite() && semi_axes.minCoeff() > 0,
          "ellipsoid semi-axes must be positive");
  require(rings >= 2 && segments >= 3 && rings <= 10000 && segments <= 10000,
          "sphere rings must be >= 2 and segments >= 3");
  TriangleMesh m;
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(-semi_axes.z()));  // south pole
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings - M_PI / 2;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.vertices.emplace_back(static_cast<float>(semi_axes.x() * std::cos(theta) * std::cos(phi)),
                              static_cast<float>(semi_axes.y() * std::cos(theta) * std::sin(phi)),
                              static_cast<float>(semi_axes.z() * std::sin(theta)));
    }
  }
  const int north = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(semi_axes.z()));
  auto ring = [segments](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.emplace_back(0, ring(1, s + 1), ring(1, s));
    m.triangles.emplace_back(north, ring(rings - 1, s), ring(rings - 1, s + 1));
    for (int r = 1; r + 1 < rings; ++r)
      quad(m, ring(r, s), ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s));
  }
  return m;
}

TriangleMesh make_sphere(double radius, int rings, int segments) {
  require(radius > 0 && std::isfinite(radius), "sphere radius must be positive");
  return make_ellipsoid(Eigen::Vector3d::Constant(radius), rings, segments);
}

TriangleMesh make_plane(double size_x, double size_y) {
  require(size_x > 0 && size_y > 0 && std::isfinite(size_x) && std::isfinite(size_y),
          "plane sizes must be positive");
  TriangleMesh m;
  const float hx = static_cast<float>(size_x / 2), hy = static_cast<float>(size_y / 2);
  m.vertices = {{-hx, -hy, 0.f}, {hx, -hy, 0.f}, {hx, hy, 0.f}, {-hx, hy, 0.f}};
  quad(m, 0, 1, 2, 3);
  return m;
}

}  // namespace dome::sim
