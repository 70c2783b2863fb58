// Whole-pipeline evaluation on held-out objects (issue 6, docs/training.md):
// each pipeline (GPD candidates or quarter-dome proposals, scored by the
// antipodal test or by trained weights) runs through detect/'s Detector on
// simulated views of held-out objects; every grasp it returns is labelled
// against the true mesh (train/ground_truth.hpp, robust labels). Reported:
// precision of the returned grasps, detections per second (grasps returned
// per second of detect() wall time, preprocessing included) and the stage
// timings.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dome/train/generator.hpp"

namespace dome::train {

struct PipelineSpec {
  std::string name;  // e.g. "gpd+lenet-15-relu"
  detect::Pipeline pipeline = detect::Pipeline::Gpd;
  std::string classifier_weights;  // empty: antipodal
  std::string proposal_weights;    // quarter dome; empty: antipodal proposals
};

struct PipelineEvalConfig {
  GeneratorConfig generator;             // objects, views, gripper, seeds
  std::string split = "test_instances";  // or test_family
  int scenes = 10;                       // objects (one view each)
  int samples = 100;                     // points sampled per scene (both pipelines)
  int top = 20;                          // grasps kept per scene (num_selected)
  int threads = 1;                       // detector threads
};

// The pipelines whose weight files exist in `weights_dir` (named
// <model>.dwt, e.g. lenet-15-relu.dwt), plus the antipodal baselines.
std::vector<PipelineSpec> default_pipelines(const std::string& weights_dir);

// Results as JSON: {"split", "scenes", "results": [{name, split, scenes,
// detections, positives, precision, seconds, detections_per_second,
// stages: {...}, error?}]}. A pipeline whose Detector refuses its
// configuration gets "error" instead of figures.
nlohmann::json evaluate_pipelines(const PipelineEvalConfig& config,
                                  const std::vector<PipelineSpec>& pipelines,
                                  const std::function<void(const std::string&)>& log = {});

}  // namespace dome::train
