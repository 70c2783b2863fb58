#include "dome/train/pipeline_eval.hpp"

#include <chrono>
#include <filesystem>
#include <map>

#include "dome/detect/detector.hpp"
#include "dome/engine/error.hpp"

namespace dome::train {

std::vector<PipelineSpec> default_pipelines(const std::string& dir) {
  namespace fs = std::filesystem;
  auto file = [&](const std::string& m) {
    const fs::path p = fs::path(dir) / (m + ".dwt");
    return !dir.empty() && fs::exists(p) ? p.string() : std::string();
  };
  std::vector<PipelineSpec> out = {{"gpd+antipodal", detect::Pipeline::Gpd, "", ""}};
  for (const std::string m : {"lenet-15-relu", "lenet-12-relu", "lenet-3-relu"})
    if (!file(m).empty()) out.push_back({"gpd+" + m, detect::Pipeline::Gpd, file(m), ""});
  out.push_back({"qd+antipodal", detect::Pipeline::QuarterDome, "", ""});
  const std::string l4 = file("lenet-4-relu"), psn = file("psn-196-relu");
  if (!l4.empty()) out.push_back({"qd+lenet-4-relu", detect::Pipeline::QuarterDome, l4, ""});
  if (!l4.empty() && !psn.empty())
    out.push_back({"qd(psn-196-relu)+lenet-4-relu", detect::Pipeline::QuarterDome, l4, psn});
  return out;
}

nlohmann::json evaluate_pipelines(const PipelineEvalConfig& c,
                                  const std::vector<PipelineSpec>& pipelines,
                                  const std::function<void(const std::string&)>& log) {
  c.generator.detector.validate();
  if (c.scenes < 1 || c.samples < 1 || c.top < 1)
    throw Error("pipeline-eval: scenes, samples and top must be >= 1");
  // The held-out objects, exactly as the generator numbers them.
  GeneratorConfig g = c.generator;
  g.train_objects = g.val_objects = 1;
  g.test_objects = c.split == "test_instances" ? c.scenes : 0;
  g.family_objects = c.split == "test_family" ? c.scenes : 0;
  if (c.split != "test_instances" && c.split != "test_family")
    throw Error("pipeline-eval: split must be test_instances or test_family");
  g.objects_per_chunk = c.scenes;
  std::vector<std::pair<std::string, uint64_t>> objects;
  for (const auto& p : plan_chunks(g))
    if (p.split == c.split) objects.insert(objects.end(), p.objects.begin(), p.objects.end());

  nlohmann::json results = nlohmann::json::array();
  for (const PipelineSpec& spec : pipelines) {
    size_t detections = 0, positives = 0;
    double seconds = 0;
    std::map<std::string, double> stages;
    std::string error;
    for (const auto& [family, seed] : objects) {
      const sim::MeshObject object = sim::make_object(
          family, seed, sim::SizeRange::for_hand(g.detector.hand, g.detector.max_aperture),
          g.segments);
      // A view index the generator never used for this object.
      const SimulatedView view = render_view(object, g.view, seed, 1000);
      detect::DetectorConfig cfg = view_config(view, g.detector);
      cfg.pipeline = spec.pipeline;
      cfg.classifier_weights = spec.classifier_weights;
      cfg.proposal_weights = spec.proposal_weights;
      cfg.num_samples = cfg.qd_samples = c.samples;
      cfg.num_selected = c.top;
      cfg.num_threads = c.threads;
      cfg.seed = seed;
      detect::Detection d;
      try {
        const detect::Detector detector(cfg);
        const auto t0 = std::chrono::steady_clock::now();
        d = detector.detect(view.input);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } catch (const Error& e) {
        error = e.what();
        break;
      }
      std::optional<double> table_z;
      const sim::MeshObject posed = pose_object(object, g.view, seed, &table_z);
      const GroundTruth truth(posed, table_z, g.detector.hand, g.truth, seed);
      for (size_t i = 0; i < d.grasps.size(); ++i)
        positives += truth.label(d.grasps[i].hand, seed * 31 + i).positive;
      detections += d.grasps.size();
      for (const auto& [name, s] : d.timings.stages) stages[name] += s;
    }
    nlohmann::json r = {
        {"name", spec.name},
        {"split", c.split},
        {"scenes", objects.size()},
        {"classifier", spec.classifier_weights.empty() ? "antipodal" : spec.classifier_weights},
        {"proposal", spec.proposal_weights.empty() ? "antipodal" : spec.proposal_weights}};
    if (!error.empty()) {
      r["error"] = error;
      r["detections"] = 0;
      r["precision"] = 0.0;
      r["detections_per_second"] = 0.0;
    } else {
      r["detections"] = detections;
      r["positives"] = positives;
      r["precision"] = detections ? static_cast<double>(positives) / detections : 0.0;
      r["seconds"] = seconds;
      r["detections_per_second"] = seconds > 0 ? detections / seconds : 0.0;
      r["stages_seconds"] = stages;
    }
    if (log) log(r.dump());
    results.push_back(r);
  }
  return {{"split", c.split},
          {"scenes", objects.size()},
          {"samples_per_scene", c.samples},
          {"grasps_kept_per_scene", c.top},
          {"threads", c.threads},
          {"results", results}};
}

}  // namespace dome::train
