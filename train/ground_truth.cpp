#include "dome/train/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "dome/engine/error.hpp"
#include "dome/sim/depth_camera.hpp"

namespace dome::train {

void GroundTruthParams::validate() const {
  if (!(contact_tolerance >= 0 && contact_tolerance < 0.02))
    throw Error("ground truth: contact_tolerance must be in [0, 0.02) m");
  if (!(palm_depth >= 0 && point_spacing > 1e-5 && point_spacing < 0.05))
    throw Error("ground truth: palm_depth must be >= 0 and point_spacing in (1e-5, 0.05) m");
  if (perturbations < 0 || perturbations > 100)
    throw Error("ground truth: perturbations must be in 0..100");
  if (!(max_rotation_deg >= 0 && max_translation >= 0))
    throw Error("ground truth: perturbation sizes must be >= 0");
  if (antipodal.min_viable < 1 || !(antipodal.extremal_thresh > 0))
    throw Error("ground truth: min_viable must be >= 1 and extremal_thresh > 0");
}

struct GroundTruth::Casters {
  std::vector<std::unique_ptr<sim::RayCaster>> components;
};

namespace {

// Uniform in [0, 1) from raw 64-bit draws (identical on every library).
double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// Ray parity along a fixed direction chosen off every axis and diagonal, so
// that rays rarely graze edges of the axis-aligned and revolved meshes.
bool inside_mesh(const sim::RayCaster& caster, const Eigen::Vector3d& p) {
  static const Eigen::Vector3d dir = Eigen::Vector3d(0.5377, 0.2911, 0.7913).normalized();
  Eigen::Vector3d o = p;
  int crossings = 0;
  for (int k = 0; k < 64; ++k) {
    const double t = caster.cast(o, dir);
    if (!std::isfinite(t)) break;
    ++crossings;
    o += (t + 1e-6) * dir;
  }
  return crossings % 2 == 1;
}

}  // namespace

GroundTruth::GroundTruth(const sim::MeshObject& object, std::optional<double> table_z,
                         HandGeometry hand, GroundTruthParams params, uint64_t seed)
    : casters_(std::make_unique<Casters>()), table_z_(table_z), hand_(hand), params_(params) {
  hand_.validate();
  params_.validate();
  if (object.components.empty()) throw Error("ground truth: the object has no components");
  for (const auto& c : object.components)
    casters_->components.push_back(std::make_unique<sim::RayCaster>(c));

  std::mt19937_64 rng(seed ^ 0x7472757468ull);
  std::vector<Eigen::Vector3f> pts, nrm;
  const double per_area = 1.0 / (params_.point_spacing * params_.point_spacing);
  for (size_t ci = 0; ci < object.components.size(); ++ci) {
    const sim::TriangleMesh& m = object.components[ci];
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const Eigen::Vector3f a = m.vertices[static_cast<size_t>(m.triangles[t][0])];
      const Eigen::Vector3f b = m.vertices[static_cast<size_t>(m.triangles[t][1])];
      const Eigen::Vector3f c = m.vertices[static_cast<size_t>(m.triangles[t][2])];
      const double area = 0.5 * (b - a).cross(c - a).norm();
      // Expected count area * density; the fraction is drawn so small
      // triangles are sampled too, without bias.
      const double expect = area * per_area;
      int n = static_cast<int>(expect);
      if (unit(rng) < expect - n) ++n;
      const Eigen::Vector3f normal = m.face_normal(t);
      for (int k = 0; k < n; ++k) {
        double u = unit(rng), v = unit(rng);
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const Eigen::Vector3f p =
            a + static_cast<float>(u) * (b - a) + static_cast<float>(v) * (c - a);
        bool buried = false;
        for (size_t cj = 0; cj < object.components.size() && !buried; ++cj)
          if (cj != ci) buried = inside_mesh(*casters_->components[cj], p.cast<double>());
        if (buried) continue;
        pts.push_back(p);
        nrm.push_back(normal);
      }
    }
  }
  if (pts.empty()) throw Error("ground truth: the object's surface has no samples");
  surface_ = detect::make_processed(std::move(pts), std::move(nrm), {});
}

GroundTruth::~GroundTruth() = default;

bool GroundTruth::inside(const Eigen::Vector3d& p) const {
  for (const auto& c : casters_->components)
    if (inside_mesh(*c, p)) return true;
  return false;
}

bool GroundTruth::passes(const HandFrame& f, GraspLabel* detail) const {
  const HandGeometry& h = hand_;
  const double half_ap = (h.hand_outer_diameter - 2 * h.finger_width) / 2;
  const double half_out = h.hand_outer_diameter / 2, hh = h.hand_height;
  const double back = f.bottom - params_.palm_depth, tol = params_.contact_tolerance;
  const Eigen::Matrix3d& R = f.rotation;
  auto world = [&](double x, double y, double z) {
    return Eigen::Vector3d(R * Eigen::Vector3d(x, y, z) + f.sample);
  };
  bool collision = false;
  // The three blocks (x range, y range) in the hand frame.
  const double blocks[3][4] = {{f.bottom, f.top, f.center - half_out, f.center - half_ap},
                               {f.bottom, f.top, f.center + half_ap, f.center + half_out},
                               {back, f.bottom, f.center - half_out, f.center + half_out}};
  for (const auto& b : blocks) {
    if (b[1] - b[0] <= 0) continue;
    if (table_z_)
      for (int k = 0; k < 8 && !collision; ++k)
        collision =
            world(b[(k & 1)], b[2 + ((k >> 1) & 1)], (k & 4) ? hh : -hh).z() < *table_z_ - tol;
    if (!collision) collision = inside(world((b[0] + b[1]) / 2, (b[2] + b[3]) / 2, 0));
  }

  thread_local std::vector<int> nbh;
  thread_local std::vector<float> d2;
  thread_local std::vector<float> lateral, nlat;
  lateral.clear();
  nlat.clear();
  if (!collision) {
    const double reach_x = std::max(std::fabs(back), std::fabs(f.top));
    const double reach =
        std::sqrt(reach_x * reach_x + std::pow(std::fabs(f.center) + half_out, 2) + hh * hh) + 1e-4;
    surface_.radius_search(f.sample.cast<float>(), reach, nbh, d2);
    const Eigen::Matrix3f Rt = R.transpose().cast<float>();
    const Eigen::Vector3f s = f.sample.cast<float>();
    const Eigen::Vector3f binormal = R.col(1).cast<float>();
    for (int i : nbh) {
      const Eigen::Vector3f p = Rt * (surface_.points[static_cast<size_t>(i)] - s);
      if (!(std::fabs(p.z()) < hh)) continue;
      const double x = p.x(), y = p.y() - f.center, ay = std::fabs(y);
      if (!(x > back && x < f.top) || !(ay < half_out)) continue;
      if (x <= f.bottom || ay >= half_ap) {  // palm or finger
        const bool touching = x <= f.bottom ? x > f.bottom - tol : x > f.top - tol;
        if (touching) continue;
        collision = true;
        break;
      }
      lateral.push_back(p.y());
      nlat.push_back(surface_.normals[static_cast<size_t>(i)].dot(binormal));
    }
  }
  const bool antipodal =
      !collision && !lateral.empty() &&
      detect::antipodal_test(lateral, nlat, params_.antipodal).full(params_.antipodal.min_viable);
  if (detail) {
    detail->collision = collision;
    detail->antipodal = antipodal;
  }
  return !collision && antipodal;
}

GraspLabel GroundTruth::label(const HandFrame& f, uint64_t seed) const {
  GraspLabel out;
  if (!passes(f, &out)) return out;
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x70657274ull);
  const Eigen::Vector3d centre =
      f.rotation * Eigen::Vector3d((f.bottom + f.top) / 2, f.center, 0) + f.sample;
  for (int k = 0; k < params_.perturbations; ++k) {
    // A uniformly random axis, an angle and a translation uniform in a ball.
    Eigen::Vector3d axis(unit(rng) * 2 - 1, unit(rng) * 2 - 1, unit(rng) * 2 - 1);
    if (axis.norm() < 1e-6) axis = Eigen::Vector3d::UnitZ();
    const double angle = params_.max_rotation_deg * M_PI / 180.0 * unit(rng);
    Eigen::Vector3d t;
    do {
      t = Eigen::Vector3d(unit(rng) * 2 - 1, unit(rng) * 2 - 1, unit(rng) * 2 - 1);
    } while (t.norm() > 1);
    const Eigen::Matrix3d dR = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    HandFrame g = f;
    g.rotation = dR * f.rotation;
    g.sample = centre + dR * (f.sample - centre) + params_.max_translation * t;
    out.votes += passes(g);
  }
  out.positive = 2 * out.votes > params_.perturbations || params_.perturbations == 0;
  return out;
}

}  // namespace dome::train
