// dome demo: a synthetic tabletop scene (Dome's own meshes, an Embree depth
// camera), grasps detected on it, JSON + PNG + the cloud written out. Needs
// no data files, so it runs on a fresh machine.
#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "dome/detect/detector.hpp"
#include "dome/detect/grasp_io.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/detect/render.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"
#include "network_choice.hpp"
#include "progress.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome demo [--out DIR] [--pipeline gpd|qd] [network options] [--seed N] [--objects N]\n"
    "                 [--threads N] [--samples N]\n"
    "  Builds a synthetic tabletop scene (a table and a few boxes, cylinders and spheres),\n"
    "  renders it with a simulated depth camera, detects grasps with Dome's shipped weights\n"
    "  (or the networks chosen below) and writes DIR/scene.pcd, DIR/grasps.json and\n"
    "  DIR/grasps.png (default DIR: dome-demo).\n" DOME_NETWORK_USAGE;

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string out = p.option("--out", "dome-demo");
  const std::string pipeline = p.option("--pipeline", "gpd");
  NetworkOptions nets;
  nets.weights = p.option("--weights");
  nets.classifier = p.option("--classifier");
  nets.proposal_weights = p.option("--proposal-weights");
  nets.proposals = p.option("--proposals");
  nets.gripper = p.option("--gripper");
  const uint64_t seed = std::stoull(p.option("--seed", "1"));
  const int objects = std::stoi(p.option("--objects", "5"));
  const int threads = std::stoi(p.option("--threads", "2"));
  const int samples = std::stoi(p.option("--samples", "500"));
  p.finish();
  // Parents too: the README's `--out out/demo` runs in a fresh clone.
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out))
    throw Error("cannot create folder '" + out + "'" + (ec ? ": " + ec.message() : ""));

  sim::TabletopOptions so;
  so.seed = seed;
  so.num_objects = objects;
  const sim::TabletopScene scene = sim::make_tabletop_scene(so);
  sim::DepthCamera camera = scene.camera;
  camera.noise.sigma_at_1m = 0.001;  // a little sensor noise, like a real depth camera
  const sim::RayCaster caster(scene.combined());
  const sim::DepthView view = caster.render(camera, threads);
  const std::string pcd = out + "/scene.pcd";
  if (pcl::io::savePCDFileBinary(pcd, view.cloud) != 0) throw Error("cannot write '" + pcd + "'");

  detect::DetectorConfig cfg;
  cfg.pipeline = detect::pipeline_from_name(pipeline);
  choose_networks(nets, cfg);
  cfg.camera_positions = {camera.position()};
  cfg.camera_rotation = camera.pose.linear();
  const Eigen::AlignedBox3d ws = scene.workspace();
  // Crop the table edges off; keep the table surface 1 cm around the objects.
  cfg.workspace = {
      {ws.min().x(), ws.max().x(), ws.min().y(), ws.max().y(), ws.min().z(), ws.max().z()}};
  cfg.workspace_grasps = cfg.workspace;
  cfg.num_threads = threads;
  cfg.num_samples = cfg.qd_samples = samples;
  cfg.seed = seed;
  // Grasps from below the table are impossible: approach within 80 degrees of straight down.
  cfg.filter_approach_direction = true;
  cfg.approach_direction = -Eigen::Vector3d::UnitZ();
  cfg.approach_thresh_rad = 80.0 * M_PI / 180.0;

  detect::InputCloud input;
  input.cloud = view.cloud;
  input.source = "synthetic tabletop (seed " + std::to_string(seed) + ")";
  const detect::Detector detector(cfg);
  SlowStageReporter reporter;
  detect::Detection d = detector.detect(input, reporter.callback());
  d.metadata["scene"] = {
      {"seed", seed}, {"objects", scene.objects.size()}, {"rendered_points", view.valid_points()}};
  nlohmann::json objs = nlohmann::json::array();
  for (const auto& o : scene.objects)
    objs.push_back(
        {{"kind", o.kind},
         {"dimensions", {o.dimensions.x(), o.dimensions.y(), o.dimensions.z()}},
         {"position",
          {o.pose.translation().x(), o.pose.translation().y(), o.pose.translation().z()}}});
  d.metadata["scene"]["object_list"] = objs;

  std::printf("scene: %zu objects, %zu points seen by a %dx%d depth camera\n", scene.objects.size(),
              view.valid_points(), camera.intrinsics.width, camera.intrinsics.height);
  std::printf("stage timings (s, %d threads):\n", threads);
  for (const auto& [name, s] : d.timings.stages) std::printf("  %-12s %9.4f\n", name.c_str(), s);
  std::printf("  %-12s %9.4f\n", "total", d.timings.total);
  std::printf("%zu grasps (classifier: %s", d.grasps.size(), detector.classifier_name().c_str());
  if (cfg.pipeline == detect::Pipeline::QuarterDome)
    std::printf(", proposals: %s", detector.proposal_name().c_str());
  std::printf(")\n");
  detect::write_json(d, out + "/grasps.json");

  // Draw with the simulated camera itself, at twice its resolution.
  detect::RenderCamera rc;
  rc.width = 2 * camera.intrinsics.width;
  rc.height = 2 * camera.intrinsics.height;
  rc.fx = 2 * camera.intrinsics.fx;
  rc.fy = 2 * camera.intrinsics.fy;
  rc.cx = 2 * camera.intrinsics.cx + 0.5;
  rc.cy = 2 * camera.intrinsics.cy + 0.5;
  rc.pose = camera.pose;
  detect::Timings t;
  detect::write_png(
      detect::render_detection(detect::preprocess(input, cfg, t), d.grasps, cfg.hand, rc),
      out + "/grasps.png");
  std::printf("wrote %s, %s/grasps.json, %s/grasps.png\n", pcd.c_str(), out.c_str(), out.c_str());
  return kExitOk;
}

Register reg("demo",
             {"synthetic tabletop scene -> grasps (JSON, PNG); needs no data files", kUsage, &run});

}  // namespace
}  // namespace dome::cli
