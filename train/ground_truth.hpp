// Ground-truth grasp labels against the true object mesh, not the partial
// cloud a camera saw (thesis section 6.3.1, issue 6):
//  * the mesh surface is sampled densely (area-uniform, with the faces'
//    outward normals); points of one component that lie inside another
//    (unions, a mug's handle) are dropped, so only the true surface remains;
//  * a hand pose is collision free if no surface point lies inside either
//    finger or the palm (a block palm_depth deep behind the fingers' base)
//    deeper than contact_tolerance behind their front faces,
//    no finger or palm centre lies inside the object (a finger entirely
//    inside a large object meets no surface point), and, with a table, no
//    corner of them lies below the table top;
//  * it is antipodal if the surface points between the fingers pass
//    detect/antipodal.hpp's test (the points within extremal_thresh of each
//    finger's first contact are the possible contacts; their normals must lie
//    in the friction cone);
//  * the label is robust: positive only if the pose passes and so does a
//    majority of `perturbations` random perturbations of it (rotations about
//    the closing region's centre up to max_rotation_deg, translations up to
//    max_translation).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/cloud.hpp"
#include "dome/encoders/geometry.hpp"
#include "dome/sim/mesh_families.hpp"

namespace dome::train {

struct GroundTruthParams {
  detect::AntipodalParams antipodal;  // GPD's 20 degrees, 6 contacts, 3 mm
  double palm_depth = 0.02;           // the palm block behind the fingers' base (m)
  // Touching is not colliding: surface points less than this deep behind
  // the palm's front face or the fingertips' faces are ignored (the
  // quarter-dome hand is pushed until it touches the cloud, and depth noise
  // puts the true surface on either side of that contact).
  double contact_tolerance = 0.003;
  double point_spacing = 0.0015;  // mean spacing of the surface samples (m)
  int perturbations = 5;
  double max_rotation_deg = 5;
  double max_translation = 0.003;
  void validate() const;  // throws dome::Error
};

struct GraspLabel {
  bool collision = false;  // the nominal pose collides
  bool antipodal = false;  // the nominal pose is antipodal
  int votes = 0;           // perturbed poses that pass (only counted if the nominal passes)
  bool positive = false;
};

class GroundTruth {
 public:
  // `object` is in world coordinates; `table_z`, if given, is the height of a
  // table top (the plane z = table_z, solid below). `seed` drives the
  // surface sampling.
  GroundTruth(const sim::MeshObject& object, std::optional<double> table_z, HandGeometry hand,
              GroundTruthParams params, uint64_t seed);
  ~GroundTruth();
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;

  // Collision free and antipodal, the nominal pose only.
  bool passes(const HandFrame& hand, GraspLabel* detail = nullptr) const;
  // The robust label; `seed` drives the perturbations (deterministic).
  GraspLabel label(const HandFrame& hand, uint64_t seed) const;

  // The dense surface samples (points and outward normals) with a search index.
  const detect::ProcessedCloud& surface() const { return surface_; }
  // True if p lies inside any component (ray parity).
  bool inside(const Eigen::Vector3d& p) const;

 private:
  struct Casters;
  std::unique_ptr<Casters> casters_;
  detect::ProcessedCloud surface_;
  std::optional<double> table_z_;
  HandGeometry hand_;
  GroundTruthParams params_;
};

}  // namespace dome::train
