// dome pipeline-eval: precision and detections per second of the two-stage
// pipelines on held-out objects (train/pipeline_eval.hpp).
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "dome/detect/config.hpp"
#include "dome/train/grippers.hpp"
#include "dome/train/pipeline_eval.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome pipeline-eval [--weights-dir DIR] [options]\n"
    "  Runs the detector's pipelines on simulated views of held-out objects and labels every\n"
    "  returned grasp against the true mesh: precision and detections per second.\n"
    "  Pipelines: gpd+antipodal, qd+antipodal, and those whose weights DIR holds\n"
    "  (lenet-15-relu.dwt, lenet-12-relu.dwt, lenet-3-relu.dwt, lenet-4-relu.dwt, "
    "psn-196-relu.dwt).\n"
    "  --split test_instances|test_family   (default test_instances)\n"
    "  --scenes N      held-out objects, one view each (default 10)\n"
    "  --samples N     points sampled per scene by both pipelines (default 100)\n"
    "  --top N         grasps kept per scene (default 20)\n"
    "  --gripper NAME  --holdout-family NAME  --seed N  --table   as for `dome dataset`\n"
    "  --threads N     detector threads (default 1)\n"
    "  --proposal-centre cloud|weights   where the qd proposal cube sits (default cloud)\n"
    "  --json OUT      write the results here (else stdout)\n";

int run(const Args& args) {
  ArgParser p(args, kUsage);
  train::PipelineEvalConfig c;
  const std::string dir = p.option("--weights-dir");
  c.split = p.option("--split", "test_instances");
  c.scenes = to_int(p.option("--scenes", "10"), "--scenes");
  c.samples = to_int(p.option("--samples", "100"), "--samples");
  c.top = to_int(p.option("--top", "20"), "--top");
  c.threads = to_int(p.option("--threads", "1"), "--threads");
  const train::Gripper g = train::gripper_by_name(p.option("--gripper", "gpd-default"));
  c.generator.gripper = g.name;
  c.generator.detector.hand = g.hand;
  c.generator.detector.image = g.image;
  c.generator.detector.max_aperture = g.max_aperture;
  c.generator.holdout_family = p.option("--holdout-family", "mug");
  c.generator.seed = static_cast<uint64_t>(to_int(p.option("--seed", "1"), "--seed"));
  c.generator.view.table = p.has("--table");
  c.generator.detector.proposal_centre =
      detect::proposal_centre_from_name(p.option("--proposal-centre", "cloud"));
  const std::string json = p.option("--json");
  p.finish();
  const nlohmann::json r = train::evaluate_pipelines(
      c, train::default_pipelines(dir), [](const std::string& line) { std::cerr << line << "\n"; });
  if (json.empty()) {
    std::cout << r.dump(1) << "\n";
  } else {
    std::ofstream f(json);
    if (!f) throw Error("cannot write " + json);
    f << r.dump(1) << "\n";
    std::cout << "pipeline-eval: wrote " << json << "\n";
  }
  return kExitOk;
}

Register reg("pipeline-eval",
             {"precision and detections/s of the pipelines on held-out objects", kUsage, &run});

}  // namespace
}  // namespace dome::cli
