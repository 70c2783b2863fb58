#include "dome/sim/mesh_families.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "dome/engine/error.hpp"

namespace dome::sim {

SizeRange SizeRange::for_hand(const HandGeometry& hand, double max_aperture) {
  hand.validate();
  const double aperture = std::min(hand.hand_outer_diameter - 2 * hand.finger_width, max_aperture);
  SizeRange r;
  r.min_extent = aperture * 1.0 / 8.5;
  r.max_extent = aperture * 7.0 / 8.5;
  r.validate();
  return r;
}

void SizeRange::validate() const {
  if (!(min_extent > 0 && max_extent >= min_extent && max_extent < 1.0))
    throw Error("object sizes: need 0 < min_extent <= max_extent < 1 m");
}

TriangleMesh MeshObject::combined() const {
  TriangleMesh m;
  for (const auto& c : components) m.append(c);
  return m;
}

Eigen::AlignedBox3f MeshObject::bounds() const { return combined().bounds(); }

const std::vector<std::string>& object_families() {
  static const std::vector<std::string> names = {
      "box", "cylinder", "ellipsoid", "capsule", "cone", "bottle", "bowl", "mug", "torus", "union"};
  return names;
}

void check_family(const std::string& family) {
  const auto& f = object_families();
  if (std::find(f.begin(), f.end(), family) != f.end()) return;
  std::string all;
  for (const auto& n : f) all += (all.empty() ? "" : ", ") + n;
  throw Error("unknown object family '" + family + "' (families: " + all + ")");
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = m.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = m.vertices[static_cast<size_t>(t[2])].cast<double>();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

bool is_closed_oriented(const TriangleMesh& m, std::string* why) {
  // Directed edge (a, b) -> count. A closed, consistently oriented mesh uses
  // each directed edge once and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    const auto rev = directed.find({e.second, e.first});
    const int r = rev == directed.end() ? 0 : rev->second;
    if (n != 1 || r != 1) {
      if (why)
        *why = "edge " + std::to_string(e.first) + "-" + std::to_string(e.second) + " used " +
               std::to_string(n) + " times, its reverse " + std::to_string(r) + " times";
      return false;
    }
  }
  if (m.triangles.empty()) {
    if (why) *why = "no triangles";
    return false;
  }
  return true;
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("mesh families: " + what);
}

// Flips every triangle of a closed mesh whose signed volume is negative, so
// that builders need not get each winding right by hand.
void orient_outward(TriangleMesh& m) {
  if (signed_volume(m) >= 0) return;
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
}

void quad(TriangleMesh& m, int a, int b, int c, int d) {
  m.triangles.emplace_back(a, b, c);
  m.triangles.emplace_back(a, c, d);
}

// Raw 64-bit draws: the same objects with every standard library.
class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed * 0x9E3779B97F4A7C15ull + 0x6F626A656374ull) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0));
  }
  int index(int n) { return static_cast<int>(rng_() % static_cast<uint64_t>(n)); }
  Eigen::Quaterniond rotation() {  // uniform random rotation (Shoemake)
    const double u1 = uniform(0, 1), u2 = uniform(0, 2 * M_PI), u3 = uniform(0, 2 * M_PI);
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2),
                              b * std::sin(u3));
  }

 private:
  std::mt19937_64 rng_;
};

TriangleMesh transformed(TriangleMesh m, const Eigen::Isometry3d& pose) {
  m.transform(pose);
  return m;
}

// One of the three simple primitives, its largest extent about `size`.
TriangleMesh simple_primitive(Draw& d, double lo, double hi, int segments) {
  switch (d.index(3)) {
    case 0:
      return make_box({d.uniform(lo, hi), d.uniform(lo, hi), d.uniform(lo, 1.5 * hi)});
    case 1:
      return make_cylinder(d.uniform(lo, hi) / 2, d.uniform(lo, 1.5 * hi), segments);
    default:
      return make_ellipsoid({d.uniform(lo, hi) / 2, d.uniform(lo, hi) / 2, d.uniform(lo, hi) / 2},
                            segments / 2, segments);
  }
}

}  // namespace

TriangleMesh make_lathe(const std::vector<Eigen::Vector2d>& p, int segments) {
  require(p.size() >= 3, "a lathe profile needs at least 3 points");
  require(segments >= 3 && segments <= 10000, "lathe segments must be in 3..10000");
  require(p.front().x() == 0 && p.back().x() == 0,
          "a lathe profile must start and end on the axis");
  for (size_t i = 1; i + 1 < p.size(); ++i)
    require(p[i].x() > 0 && p[i].allFinite(), "lathe profile radii must be positive inside");
  for (size_t i = 1; i < p.size(); ++i)
    require((p[i] - p[i - 1]).norm() > 1e-9, "lathe profile has repeated points");
  TriangleMesh m;
  const int rings = static_cast<int>(p.size()) - 2;
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(p.front().y()));
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      const Eigen::Vector2d& q = p[static_cast<size_t>(r) + 1];
      m.vertices.emplace_back(static_cast<float>(q.x() * std::cos(a)),
                              static_cast<float>(q.x() * std::sin(a)), static_cast<float>(q.y()));
    }
  const int top = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.f, 0.f, static_cast<float>(p.back().y()));
  auto v = [segments](int r, int s) { return 1 + r * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.emplace_back(0, v(0, s + 1), v(0, s));
    m.triangles.emplace_back(top, v(rings - 1, s), v(rings - 1, s + 1));
    for (int r = 0; r + 1 < rings; ++r) quad(m, v(r, s), v(r, s + 1), v(r + 1, s + 1), v(r + 1, s));
  }
  orient_outward(m);
  return m;
}

TriangleMesh make_torus(double R, double r, int segments, int tube_segments) {
  require(r > 0 && R > r && std::isfinite(R), "torus needs 0 < minor radius < major radius");
  require(segments >= 3 && tube_segments >= 3 && segments <= 10000 && tube_segments <= 10000,
          "torus segments must be >= 3");
  TriangleMesh m;
  for (int s = 0; s < segments; ++s) {
    const double u = 2 * M_PI * s / segments;
    for (int t = 0; t < tube_segments; ++t) {
      const double w = 2 * M_PI * t / tube_segments;
      const double rr = R + r * std::cos(w);
      m.vertices.emplace_back(static_cast<float>(rr * std::cos(u)),
                              static_cast<float>(rr * std::sin(u)),
                              static_cast<float>(r * std::sin(w)));
    }
  }
  auto v = [&](int s, int t) { return (s % segments) * tube_segments + (t % tube_segments); };
  for (int s = 0; s < segments; ++s)
    for (int t = 0; t < tube_segments; ++t)
      quad(m, v(s, t), v(s + 1, t), v(s + 1, t + 1), v(s, t + 1));
  orient_outward(m);
  return m;
}

TriangleMesh make_arc_tube(double R, double r, double a0, double a1, int segments,
                           int tube_segments) {
  require(r > 0 && R > r && std::isfinite(R), "arc tube needs 0 < tube radius < arc radius");
  require(a1 > a0 && a1 - a0 < 2 * M_PI, "arc tube angles need a0 < a1 < a0 + 2 pi");
  require(segments >= 1 && tube_segments >= 3 && segments <= 10000 && tube_segments <= 10000,
          "arc tube segments out of range");
  TriangleMesh m;
  for (int s = 0; s <= segments; ++s) {
    const double a = a0 + (a1 - a0) * s / segments;
    const Eigen::Vector3d c(R * std::cos(a), 0, R * std::sin(a)), n1(std::cos(a), 0, std::sin(a)),
        n2(0, 1, 0);
    for (int t = 0; t < tube_segments; ++t) {
      const double w = 2 * M_PI * t / tube_segments;
      m.vertices.push_back((c + r * (std::cos(w) * n1 + std::sin(w) * n2)).cast<float>());
    }
  }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(static_cast<float>(R * std::cos(a0)), 0.f,
                          static_cast<float>(R * std::sin(a0)));
  m.vertices.emplace_back(static_cast<float>(R * std::cos(a1)), 0.f,
                          static_cast<float>(R * std::sin(a1)));
  auto v = [&](int s, int t) { return s * tube_segments + (t % tube_segments); };
  for (int t = 0; t < tube_segments; ++t) {
    for (int s = 0; s < segments; ++s) quad(m, v(s, t), v(s + 1, t), v(s + 1, t + 1), v(s, t + 1));
    m.triangles.emplace_back(c0, v(0, t), v(0, t + 1));
    m.triangles.emplace_back(c0 + 1, v(segments, t + 1), v(segments, t));
  }
  orient_outward(m);
  return m;
}

namespace {

std::vector<TriangleMesh> build(const std::string& family, Draw& d, double lo, double hi, int seg) {
  using V = Eigen::Vector2d;
  if (family == "box")
    return {make_box({d.uniform(lo, hi), d.uniform(lo, hi), d.uniform(lo, 2 * hi)})};
  if (family == "cylinder")
    return {make_cylinder(d.uniform(lo, hi) / 2, d.uniform(lo, 2 * hi), seg)};
  if (family == "ellipsoid") {
    const double a = d.uniform(lo, hi) / 2;
    // A quarter of them spheres, the rest with independent semi-axes.
    if (d.uniform(0, 1) < 0.25) return {make_sphere(a, seg / 2, seg)};
    return {make_ellipsoid({a, d.uniform(lo, hi) / 2, d.uniform(lo, 1.5 * hi) / 2}, seg / 2, seg)};
  }
  if (family == "capsule") {
    const double r = d.uniform(lo, hi) / 2, len = d.uniform(0.2 * hi, 1.5 * hi);
    std::vector<V> p = {V(0, -len / 2 - r)};
    const int q = std::max(2, seg / 4);
    for (int i = 1; i <= q; ++i) {  // bottom hemisphere, then the top one
      const double a = -M_PI / 2 + M_PI / 2 * i / q;
      p.emplace_back(r * std::cos(a), -len / 2 + r * std::sin(a));
    }
    for (int i = 0; i < q; ++i) {
      const double a = M_PI / 2 * i / q;
      p.emplace_back(r * std::cos(a), len / 2 + r * std::sin(a));
    }
    p.emplace_back(0, len / 2 + r);
    return {make_lathe(p, seg)};
  }
  if (family == "cone") {
    const double r = d.uniform(std::max(lo, 0.3 * hi), hi) / 2,
                 h = d.uniform(std::max(lo, 0.3 * hi), 1.5 * hi);
    // A small flat top keeps the apex from being a needle a finger cannot meet.
    const double top = r * d.uniform(0.0, 0.4);
    std::vector<V> p = {V(0, -h / 2), V(r, -h / 2)};
    if (top > 1e-3) p.emplace_back(top, h / 2);
    p.emplace_back(0, h / 2);
    return {make_lathe(p, seg)};
  }
  if (family == "bottle") {
    const double rb = d.uniform(std::max(lo, 0.4 * hi), hi) / 2;
    const double hb = d.uniform(0.8 * hi, 2 * hi), hs = rb * d.uniform(0.4, 1.0);
    const double rn = std::max(0.004, rb * d.uniform(0.25, 0.5)), hn = rb * d.uniform(0.6, 1.6);
    std::vector<V> p = {V(0, 0), V(rb, 0), V(rb, hb)};
    for (int i = 1; i <= 6; ++i) {  // shoulder: a cosine blend from body to neck
      const double s = i / 6.0;
      p.emplace_back(rn + (rb - rn) * 0.5 * (1 + std::cos(M_PI * s)), hb + hs * s);
    }
    p.emplace_back(rn, hb + hs + hn);
    p.emplace_back(0, hb + hs + hn);
    return {make_lathe(p, seg)};
  }
  if (family == "bowl") {
    const double R = d.uniform(std::max(lo, 0.6 * hi), 1.5 * hi) / 2, H = R * d.uniform(0.6, 1.2);
    const double t = d.uniform(0.003, 0.006), rb = 0.5 * R;
    std::vector<V> p = {V(0, 0)};
    const int n = 8;
    for (int i = 0; i <= n; ++i) {  // outer wall, up
      const double s = static_cast<double>(i) / n;
      p.emplace_back(rb + (R - rb) * std::sin(M_PI / 2 * s), H * s);
    }
    for (int i = n; i >= 0; --i) {  // inner wall, down
      const double s = static_cast<double>(i) / n;
      p.emplace_back(rb - t + (R - rb) * std::sin(M_PI / 2 * s), t + (H - t) * s);
    }
    p.emplace_back(0, t);
    return {make_lathe(p, seg)};
  }
  if (family == "mug") {
    const double R = d.uniform(std::max(lo, 0.5 * hi), hi) / 2, H = 2 * R * d.uniform(0.8, 1.4);
    const double t = d.uniform(0.003, 0.005);
    TriangleMesh body =
        make_lathe({V(0, 0), V(R, 0), V(R, H), V(R - t, H), V(R - t, t), V(0, t)}, seg);
    // Handle: an arc bulging out of the wall, its ends buried half a wall
    // thickness deep in it.
    const double tube = d.uniform(0.004, 0.007);
    const double arc = std::min(d.uniform(0.25, 0.4) * H, H / 2 - tube - 1e-3);
    const double over = std::asin(std::min(0.9, t / (2 * arc)));
    TriangleMesh handle = make_arc_tube(arc, tube, -M_PI / 2 - over, M_PI / 2 + over, 16, 12);
    handle.transform(Eigen::Isometry3d(Eigen::Translation3d(R, 0, H / 2)));
    return {body, handle};
  }
  if (family == "torus") {
    const double D = d.uniform(std::max(lo, 0.4 * hi), hi);
    const double r = std::max(0.004, D / 2 * d.uniform(0.15, 0.35));
    return {make_torus(D / 2 - r, r, seg, std::max(8, seg / 2))};
  }
  if (family == "union") {
    // Two primitives, the second centred on the first's surface region so
    // that they overlap, each with its own orientation.
    TriangleMesh a = transformed(simple_primitive(d, lo, hi, seg), Eigen::Isometry3d(d.rotation()));
    TriangleMesh b = simple_primitive(d, lo, hi, seg);
    const Eigen::Vector3f ha = a.bounds().sizes() / 2;
    Eigen::Vector3d dir(d.uniform(-1, 1), d.uniform(-1, 1), d.uniform(-1, 1));
    if (dir.norm() < 1e-6) dir = Eigen::Vector3d::UnitZ();
    dir.normalize();
    const double reach =
        std::abs(dir.x()) * ha.x() + std::abs(dir.y()) * ha.y() + std::abs(dir.z()) * ha.z();
    Eigen::Isometry3d pose = Eigen::Translation3d(dir * reach * d.uniform(0.5, 0.9)) * d.rotation();
    return {a, transformed(b, pose)};
  }
  check_family(family);
  return {};
}

}  // namespace

MeshObject make_object(const std::string& family, uint64_t seed, const SizeRange& range,
                       int segments) {
  check_family(family);
  range.validate();
  require(segments >= 8 && segments <= 512, "object segments must be in 8..512");
  // The family's name enters the seed: seed k of two families differ.
  uint64_t h = seed;
  for (char c : family) h = h * 131 + static_cast<unsigned char>(c);
  Draw d(h);
  MeshObject o;
  o.family = family;
  o.seed = seed;
  o.components = build(family, d, range.min_extent, range.max_extent, segments);
  // Centre the bounding box on the origin.
  const Eigen::Vector3d c = o.bounds().center().cast<double>();
  for (auto& m : o.components) m.transform(Eigen::Isometry3d(Eigen::Translation3d(-c)));
  for (const auto& m : o.components) m.validate();
  return o;
}

}  // namespace dome::sim
