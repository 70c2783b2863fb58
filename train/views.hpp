// Simulated views of one training object (issue 6): the object is posed in
// the world (a random rotation in free space, or standing upright with a
// random yaw on a table), a depth camera on a sphere of `distance` around it
// looks at its centre, and the rendered cloud goes through the detector's own
// preprocessing (detect/preprocess.hpp), so the cloud the generator encodes is
// the one inference would see.
#pragma once

#include <cstdint>
#include <optional>

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/mesh_families.hpp"

namespace dome::train {

struct ViewParams {
  double distance = 0.5;  // camera distance from the object centre (m)
  // A structured-light sensor's figures: noise 1.5 mm and quantisation 2.5 mm
  // at 1 m (both grow with depth^2), pixels seen at more than 75 degrees from
  // the surface normal dropped.
  double sigma_at_1m = 0.0015, quantization_at_1m = 0.0025, max_incidence_deg = 75;
  int width = 320, height = 240;
  double horizontal_fov_deg = 58;
  bool table = false;             // object on a table plane (z = 0), camera above it
  double min_elevation_deg = 20;  // with a table: lowest camera elevation
  void validate() const;          // throws dome::Error
};

struct SimulatedView {
  sim::MeshObject object;         // in world coordinates
  std::optional<double> table_z;  // the table top, if any
  sim::DepthCamera camera;
  detect::InputCloud input;    // the rendered organized cloud (no normals)
  size_t rendered_points = 0;  // object pixels hit (table excluded)
};

// The object posed for view `view_index` of `seed` (deterministic). The
// pose depends on the seed only, so every view of one object sees the same
// posed object.
sim::MeshObject pose_object(const sim::MeshObject& object, const ViewParams& params, uint64_t seed,
                            std::optional<double>* table_z);

SimulatedView render_view(const sim::MeshObject& object, const ViewParams& params, uint64_t seed,
                          int view_index);

// The detector configuration for a view: camera position and rotation, and a
// workspace box around the object (0.1 m margin; above the table if any).
detect::DetectorConfig view_config(const SimulatedView& view, detect::DetectorConfig base);

}  // namespace dome::train
