// The synthetic ~100k-point tabletop scene the benchmark suites measure
// detection on (seed 1, six objects, a 400 x 300 depth camera 0.6 m away with
// 1 mm depth noise at 1 m), with the camera and workspace set in `cfg`.
#pragma once

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"

namespace dome::cli {

inline detect::InputCloud tabletop_cloud(detect::DetectorConfig& cfg) {
  sim::TabletopOptions so;
  so.seed = 1;
  so.num_objects = 6;
  so.intrinsics = sim::CameraIntrinsics::from_fov(400, 300, 58);
  so.camera_distance = 0.6;
  const sim::TabletopScene scene = sim::make_tabletop_scene(so);
  sim::DepthCamera cam = scene.camera;
  cam.noise.sigma_at_1m = 0.001;
  const sim::RayCaster caster(scene.combined());
  detect::InputCloud in;
  in.cloud = caster.render(cam, 2).cloud;
  in.source = "synthetic tabletop";
  cfg.camera_positions = {cam.position()};
  cfg.camera_rotation = cam.pose.linear();
  const auto ws = scene.workspace();
  cfg.workspace = {
      {ws.min().x(), ws.max().x(), ws.min().y(), ws.max().y(), ws.min().z(), ws.max().z()}};
  cfg.workspace_grasps = cfg.workspace;
  return in;
}

}  // namespace dome::cli
