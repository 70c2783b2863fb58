// Procedural object families for Dome's training data (issue 6): boxes,
// cylinders, ellipsoids, capsules, cones, bottles, bowls, mugs, tori and
// unions of two primitives, each with random dimensions drawn from a seed.
//
// Every object is a set of closed (watertight) components, wound so that face
// normals point outward; unions and mug handles overlap their partner, and
// the component list lets the ground-truth labeller drop surface points that
// lie inside another component (train/ground_truth.hpp). Objects are centred
// on the origin of their own frame with z up (standing upright).
//
// Sizes follow the gripper: the part to grasp (the diameter of a cylinder,
// the width of a box, a mug's body...) has extents within [min, max] of
// SizeRange, the thesis' 1-7 cm for an 8.5 cm aperture scaled to the hand's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dome/encoders/geometry.hpp"
#include "dome/sim/mesh.hpp"

namespace dome::sim {

struct SizeRange {
  double min_extent = 0.01, max_extent = 0.07;
  // The thesis' ratios (1/8.5 and 7/8.5 of the aperture) applied to
  // min(hand aperture, max_aperture): the aperture is hand_outer_diameter - 2
  // finger_width, max_aperture the detector's aperture filter.
  static SizeRange for_hand(const HandGeometry& hand, double max_aperture = 0.085);
  void validate() const;  // throws dome::Error
};

struct MeshObject {
  std::string family;
  uint64_t seed = 0;
  std::vector<TriangleMesh> components;  // each closed and outward-facing
  TriangleMesh combined() const;         // all components appended
  Eigen::AlignedBox3f bounds() const;
};

// Family names in a fixed order: box, cylinder, ellipsoid, capsule, cone,
// bottle, bowl, mug, torus, union.
const std::vector<std::string>& object_families();
// Throws dome::Error naming the valid families for an unknown name.
void check_family(const std::string& family);

// Deterministic in (family, seed, range). `segments` sets the resolution of
// round shapes (around the axis).
MeshObject make_object(const std::string& family, uint64_t seed, const SizeRange& range,
                       int segments = 32);

// Building blocks (also used by the tests).
// Surface of revolution about z of a profile (r, z) that starts and ends on
// the axis (r = 0 at the first and last point, r > 0 in between); the profile
// runs from the bottom pole upward so that normals point outward.
TriangleMesh make_lathe(const std::vector<Eigen::Vector2d>& profile, int segments);
// Torus about z: major radius R (centre of the tube), tube radius r < R.
TriangleMesh make_torus(double major_radius, double minor_radius, int segments = 32,
                        int tube_segments = 16);
// A tube of radius r swept along an arc of radius R in the xz plane about
// the origin, from angle a0 to a1 (radians, measured from +x toward +z),
// closed by flat caps.
TriangleMesh make_arc_tube(double arc_radius, double tube_radius, double a0, double a1,
                           int segments = 16, int tube_segments = 12);

// Topology check: every edge is shared by exactly two triangles that use it
// in opposite directions (closed, consistently oriented). On failure returns
// false and describes the first problem in `why`.
bool is_closed_oriented(const TriangleMesh& mesh, std::string* why = nullptr);
// Signed volume (positive for outward-facing closed meshes).
double signed_volume(const TriangleMesh& mesh);

}  // namespace dome::sim
