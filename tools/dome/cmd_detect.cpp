// dome detect: grasps from a point cloud file, as JSON / CSV / PNG.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "dome/detect/detector.hpp"
#include "dome/detect/grasp_io.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/detect/render.hpp"
#include "network_choice.hpp"
#include "progress.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome detect CLOUD.pcd|CLOUD.ply [options]\n"
    "  Detects 6-DOF parallel-jaw grasps and prints the time of every stage.\n"
    "  --pipeline gpd|qd       GPD's geometric candidates (default) or the quarter-dome "
    "proposals\n" DOME_NETWORK_USAGE
    "  --config FILE.cfg       GPD configuration file (keys that apply are used; others warned)\n"
    "  --threads N             threads (default: the config's num_threads, else 1; 0 = all cores)\n"
    "  --samples N             points to sample (default: config / 500)\n"
    "  --seed N                sampling seed (default 1)\n"
    "  --camera \"X Y Z\"        camera position (default: the config's, else the origin)\n"
    "  --top N                 grasps to keep (num_selected, default 100)\n"
    "  --bf16                  opt-in: network convolutions in bfloat16 (AVX-512 BF16 CPUs)\n"
    "  --proposal-centre cloud|weights  qd: centre the proposal cube on the cloud's centroid\n"
    "                          (default) or on the point the weight file records\n"
    "  --json OUT  --csv OUT  --png OUT   outputs\n"
    "  Exit codes: 0 ok, 1 bad input, 2 internal error.\n";

Eigen::Vector3d parse_vec3(const std::string& s, const char* what) {
  std::istringstream is(s);
  Eigen::Vector3d v;
  if (!(is >> v.x() >> v.y() >> v.z()))
    throw Error(std::string(what) + " needs three numbers \"X Y Z\"");
  return v;
}

int parse_int(const std::string& s, const char* what) {
  try {
    size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= -1000000000L && v <= 1000000000L) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw Error(std::string(what) + ": '" + s + "' is not an integer");
}

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string pipeline = p.option("--pipeline", "gpd");
  NetworkOptions nets;
  nets.weights = p.option("--weights");
  nets.classifier = p.option("--classifier");
  nets.proposal_weights = p.option("--proposal-weights");
  nets.proposals = p.option("--proposals");
  nets.gripper = p.option("--gripper");
  const std::string cfg_file = p.option("--config");
  const std::string threads = p.option("--threads");
  const std::string samples = p.option("--samples");
  const std::string seed = p.option("--seed");
  const std::string camera = p.option("--camera");
  const std::string top = p.option("--top");
  const bool bf16 = p.has("--bf16");
  const std::string centre = p.option("--proposal-centre");
  const std::string json_out = p.option("--json"), csv_out = p.option("--csv"),
                    png_out = p.option("--png");
  const auto pos = p.positional();
  p.finish();
  if (pos.size() != 1) throw Error(std::string("expected one point cloud file\n") + kUsage);

  detect::DetectorConfig cfg;
  if (!cfg_file.empty()) {
    std::vector<std::string> warnings;
    detect::read_gpd_config(cfg_file, cfg, warnings);
    for (const auto& w : warnings) std::cerr << "dome detect: warning: " << w << "\n";
  }
  cfg.pipeline = detect::pipeline_from_name(pipeline);
  choose_networks(nets, cfg);
  cfg.bf16 = cfg.bf16 || bf16;
  if (!threads.empty()) cfg.num_threads = parse_int(threads, "--threads");
  if (!samples.empty()) cfg.num_samples = cfg.qd_samples = parse_int(samples, "--samples");
  if (!seed.empty()) cfg.seed = static_cast<uint64_t>(parse_int(seed, "--seed"));
  if (!top.empty()) cfg.num_selected = parse_int(top, "--top");
  if (!camera.empty()) cfg.camera_positions = {parse_vec3(camera, "--camera")};
  if (!centre.empty()) cfg.proposal_centre = detect::proposal_centre_from_name(centre);

  const detect::InputCloud input = detect::load_cloud(pos[0]);
  const detect::Detector detector(cfg);
  SlowStageReporter reporter;
  const detect::Detection d = detector.detect(input, reporter.callback());

  std::printf("%s: %zu points loaded, %d after preprocessing; pipeline %s, classifier %s\n",
              pos[0].c_str(), input.cloud.size(),
              d.metadata["cloud"]["points_preprocessed"].get<int>(), pipeline.c_str(),
              detector.classifier_name().c_str());
  if (cfg.pipeline == detect::Pipeline::QuarterDome)
    std::printf("proposals: %s\n", detector.proposal_name().c_str());
  std::printf("stage timings (s, %d threads):\n", d.metadata["threads"].get<int>());
  for (const auto& [name, s] : d.timings.stages) std::printf("  %-12s %9.4f\n", name.c_str(), s);
  std::printf("  %-12s %9.4f\n", "total", d.timings.total);
  std::printf("%zu grasps selected", d.grasps.size());
  if (!d.grasps.empty()) {
    const auto& g = d.grasps[0];
    const Eigen::Vector3d p = g.position();
    const Eigen::Quaterniond q = g.quaternion();
    std::printf(
        "; best: score %.3f, position (%.4f %.4f %.4f), quaternion wxyz (%.4f %.4f %.4f %.4f), "
        "width %.4f",
        g.score, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), g.width);
  }
  std::printf("\n");
  if (!d.metadata.value("notes", std::string()).empty())
    std::printf("note: %s\n", d.metadata["notes"].get<std::string>().c_str());
  if (!json_out.empty()) {
    detect::write_json(d, json_out);
    std::printf("wrote %s\n", json_out.c_str());
  }
  if (!csv_out.empty()) {
    detect::write_csv(d, csv_out);
    std::printf("wrote %s\n", csv_out.c_str());
  }
  if (!png_out.empty()) {
    // Re-run preprocessing for the picture (cheap next to detection) so the
    // drawn cloud is the one the detector saw.
    detect::Timings t;
    const detect::ProcessedCloud cloud = detect::preprocess(input, cfg, t);
    const auto cam = detect::fit_camera(cloud.points, cfg.camera_positions[0], cfg.camera_rotation);
    detect::write_png(detect::render_detection(cloud, d.grasps, cfg.hand, cam), png_out);
    std::printf("wrote %s\n", png_out.c_str());
  }
  return kExitOk;
}

Register reg("detect",
             {"detect grasps in a point cloud (PCD/PLY) -> JSON, CSV, PNG", kUsage, &run});

}  // namespace
}  // namespace dome::cli
