// dome dataset: generates Dome's training data (train/generator.hpp,
// docs/training.md): procedural objects, simulated views, labels against the
// true meshes, images from Dome's encoders. Resumable; parallel.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "dome/train/generator.hpp"
#include "dome/train/grippers.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome dataset --out DIR [options]\n"
    "  Generates labelled grasp images for lenet-15/12/3 (GPD candidates), lenet-4 and psn-196\n"
    "  (quarter-dome poses) in DIR/<model>/ (manifest.json + chunks; docs/training.md).\n"
    "  Finished chunks are skipped, so rerunning resumes an interrupted run.\n"
    "  --size tiny|small|default|large  preset object counts (default: default)\n"
    "  --train N --val N --test N --test-family N   objects per split (override the preset)\n"
    "  --views N               views per object (preset)\n"
    "  --gpd-samples N         GPD sample points per view (preset)\n"
    "  --qd-samples N          quarter-dome sample points per view (preset)\n"
    "  --qd-grasps N           lenet-4 images per quarter-dome point (default 4)\n"
    "  --outputs a,b,...       models to make data for (default: lenet-15,lenet-12,lenet-3,\n"
    "                          lenet-4,psn-196)\n"
    "  --gripper NAME          gpd-default (default) or robotiq-2f85\n"
    "  --holdout-family NAME   family kept out of training for test_family (default mug)\n"
    "  --table                 objects stand on a table; cameras above it\n"
    "  --chunk-objects N       objects per chunk (default 8)\n"
    "  --threads N             chunks generated at once (default 2)\n"
    "  --seed N                base seed (default 1)\n"
    "  --quiet                 no progress bar\n"
    "  Exit codes: 0 ok, 1 bad input, 2 internal error.\n";

struct Preset {
  int train, val, test, family, views, gpd, qd;
};

Preset preset(const std::string& size) {
  // docs/training.md has the measured time of each.
  if (size == "tiny") return {12, 3, 3, 3, 2, 6, 3};
  if (size == "small") return {40, 8, 8, 8, 2, 4, 6};
  if (size == "default") return {300, 30, 30, 30, 3, 4, 12};
  if (size == "large") return {900, 90, 90, 90, 3, 4, 16};
  throw Error("--size must be tiny, small, default or large, got '" + size + "'");
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

int run(const Args& args) {
  ArgParser p(args, kUsage);
  train::GeneratorConfig c;
  c.out_dir = p.option("--out");
  const Preset pr = preset(p.option("--size", "default"));
  c.train_objects = to_int(p.option("--train", std::to_string(pr.train)), "--train");
  c.val_objects = to_int(p.option("--val", std::to_string(pr.val)), "--val");
  c.test_objects = to_int(p.option("--test", std::to_string(pr.test)), "--test");
  c.family_objects = to_int(p.option("--test-family", std::to_string(pr.family)), "--test-family");
  c.views_per_object = to_int(p.option("--views", std::to_string(pr.views)), "--views");
  c.gpd_samples = to_int(p.option("--gpd-samples", std::to_string(pr.gpd)), "--gpd-samples");
  c.qd_samples = to_int(p.option("--qd-samples", std::to_string(pr.qd)), "--qd-samples");
  c.qd_grasps_per_sample = to_int(p.option("--qd-grasps", "4"), "--qd-grasps");
  const std::string outputs = p.option("--outputs");
  if (!outputs.empty()) c.outputs = split_list(outputs);
  const train::Gripper g = train::gripper_by_name(p.option("--gripper", "gpd-default"));
  c.gripper = g.name;
  c.detector.hand = g.hand;
  c.detector.image = g.image;
  c.detector.max_aperture = g.max_aperture;
  c.holdout_family = p.option("--holdout-family", "mug");
  c.view.table = p.has("--table");
  c.objects_per_chunk = to_int(p.option("--chunk-objects", "8"), "--chunk-objects");
  c.threads = to_int(p.option("--threads", "2"), "--threads");
  c.seed = static_cast<uint64_t>(to_int(p.option("--seed", "1"), "--seed"));
  const bool quiet = p.has("--quiet");
  p.finish();
  if (c.out_dir.empty()) throw Error(std::string("--out is required\n") + kUsage);

  const auto start = std::chrono::steady_clock::now();
  auto bar = [&](int done, int total) {
    if (quiet) return;
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int width = 30, fill = total > 0 ? width * done / total : width;
    static int first = -1;
    if (first < 0) first = done;  // resumed objects do not count toward the rate
    const double rate = s > 0 ? (done - first) / s : 0;
    const double eta = rate > 0 ? (total - done) / rate : 0;
    std::fprintf(stderr, "\rdataset [%s%s] %d/%d objects  %.2f obj/s  ETA %.0f s   ",
                 std::string(static_cast<size_t>(fill), '#').c_str(),
                 std::string(static_cast<size_t>(width - fill), '.').c_str(), done, total, rate,
                 eta);
    if (done == total) std::fprintf(stderr, "\n");
  };
  const train::GenerateResult r = train::generate_dataset(c, bar);
  std::cout << "dataset: " << c.out_dir << ": " << r.chunks << " chunks generated, " << r.skipped
            << " already done, " << r.seconds << " s\n";
  for (const auto& o : c.outputs) std::cout << "  " << c.out_dir << "/" << o << "/manifest.json\n";
  return kExitOk;
}

Register reg("dataset", {"generate training data (objects, views, labels, images)", kUsage, &run});

}  // namespace
}  // namespace dome::cli
