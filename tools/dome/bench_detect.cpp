// The `detect` suite of dome bench: per-stage wall time of grasp detection
// (median over repeated runs), on GPD's krylon cloud when ../shared is there
// (DOME_SHARED_DIR overrides) and on a synthetic ~100k-point tabletop scene,
// with GPD's own figures for the same stages on this machine kind
// (../shared/design/ANCHORS.md) alongside.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>

#include "bench_suite.hpp"
#include "bench_tabletop.hpp"
#include "dome/detect/detector.hpp"
#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/models/models.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

std::string shared_dir() {
  const char* env = std::getenv("DOME_SHARED_DIR");
  return env ? env : "../shared";
}

bool exists(const std::string& p) { return std::ifstream(p).good(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Median seconds per stage over `repeats` detections (after one warm-up).
std::map<std::string, double> stage_medians(const detect::Detector& det,
                                            const detect::InputCloud& in, int repeats,
                                            detect::Detection* last = nullptr) {
  det.detect(in);
  std::map<std::string, std::vector<double>> runs;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const detect::Detection d = det.detect(in);
    double pre = 0;
    for (const auto& [name, s] : d.timings.stages) {
      runs[name].push_back(s);
      if (name == "workspace" || name == "voxelize" || name == "outliers" || name == "normals" ||
          name == "index")
        pre += s;
    }
    runs["preprocess"].push_back(pre);
    runs["total"].push_back(d.timings.total);
    if (last) *last = d;
  }
  std::map<std::string, double> out;
  for (auto& [name, v] : runs) out[name] = median(v);
  return out;
}

void emit_stage(const BenchEmit& emit, const std::string& scene, const std::string& pipeline,
                const std::string& stage, int threads, double seconds, const nlohmann::json& extra,
                double gpd_seconds = 0) {
  nlohmann::json j = {{"suite", "detect"}, {"scene", scene},     {"pipeline", pipeline},
                      {"stage", stage},    {"threads", threads}, {"ms", seconds * 1e3}};
  if (gpd_seconds > 0) {
    j["gpd_ms"] = gpd_seconds * 1e3;
    j["speedup_vs_gpd"] = seconds > 0 ? gpd_seconds / seconds : 0.0;
  }
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  emit(j);
}

// GPD's figures on this machine kind (ANCHORS.md), by threads (1, 2).
double gpd_figure(const std::string& what, int threads) {
  static const std::map<std::string, std::pair<double, double>> f = {
      {"krylon-candidates", {0.54, 0.28}},
      {"tabletop-normals", {1.86, 1.14}},
      {"tabletop-candidates", {0.97, 0.59}},
      {"krylon-encode15-per-candidate", {1 / 675.0, 1 / 970.0}},
      {"krylon-classify15-per-candidate", {1 / 345.0, 1 / 345.0}}};
  const auto it = f.find(what);
  if (it == f.end() || (threads != 1 && threads != 2)) return 0;
  return threads == 1 ? it->second.first : it->second.second;
}

void run_detect(const BenchOptions& options, const BenchEmit& emit) {
  const int repeats = options.quick ? 2 : std::max(3, options.repeats);
  const std::string dir = "/tmp";
  const std::string l15 = dir + "/dome-bench-lenet15.dome", l4 = dir + "/dome-bench-lenet4.dome",
                    psn = dir + "/dome-bench-psn196.dome";
  random_weights(models::lenet(15, false), 1).write(l15);
  random_weights(models::lenet(4, false), 1).write(l4);
  random_weights(models::psn196(false), 1).write(psn);

  const std::string krylon = shared_dir() + "/data/gpd/krylon.pcd";
  const std::string gpd_cloud =
      shared_dir() + "/fixtures/gpd-krylon/krylon_preprocessed_normals.f32";
  for (int threads : options.threads) {
    if (exists(krylon)) {
      const detect::InputCloud in = detect::load_cloud(krylon);
      detect::DetectorConfig cfg;
      cfg.num_threads = threads;
      cfg.num_samples = 500;
      const detect::Detector det(cfg);
      detect::Detection d;
      auto m = stage_medians(det, in, repeats, &d);
      const nlohmann::json info = {{"points", d.metadata["cloud"]["points_preprocessed"]},
                                   {"candidates", d.metadata["candidates"]}};
      emit_stage(emit, "krylon", "gpd", "preprocess", threads, m["preprocess"], info);
      emit_stage(emit, "krylon", "gpd", "candidates", threads, m["candidates"], info,
                 gpd_figure("krylon-candidates", threads));
      // GPD's own preprocessed cloud (3,366 points with its duplicates), as GPD measured it.
      if (exists(gpd_cloud)) {
        std::ifstream f(gpd_cloud, std::ios::binary);
        std::vector<float> raw(3366 * 6);
        f.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4));
        std::vector<Eigen::Vector3f> p, n;
        for (size_t i = 0; i < 3366; ++i)
          p.emplace_back(raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]),
              n.emplace_back(raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]);
        const detect::ProcessedCloud pc = detect::make_processed(p, n, {Eigen::Vector3d::Zero()});
        const std::vector<int> samples = detect::draw_samples(pc.size(), 500, 1);
        ThreadPool pool(threads);
        detect::CandidateStats st;
        BenchOptions o = options;
        const double s = median_seconds_per_call(
            o, [&] { detect::gpd_candidates(pc, samples, cfg, pool, &st); });
        emit_stage(emit, "krylon-gpd-cloud", "gpd", "candidates", threads, s,
                   {{"points", pc.size()}, {"candidates", st.candidates}},
                   gpd_figure("krylon-candidates", threads));
      }
      // Images and classifier (untrained weights: timing only).
      cfg.classifier_weights = l15;
      const detect::Detector det15(cfg);
      m = stage_medians(det15, in, repeats, &d);
      const double n15 = d.metadata["candidates_after_filter"].get<double>();
      emit_stage(emit, "krylon", "gpd", "encode-15ch", threads, m["encode"], {{"candidates", n15}},
                 n15 * gpd_figure("krylon-encode15-per-candidate", threads));
      emit_stage(emit, "krylon", "gpd", "classify-lenet15", threads, m["classify"],
                 {{"candidates", n15}},
                 n15 * gpd_figure("krylon-classify15-per-candidate", threads));
    }
    // The ~100k-point tabletop scene.
    detect::DetectorConfig cfg;
    const detect::InputCloud in = tabletop_cloud(cfg);
    size_t finite = 0;
    for (const auto& p : in.cloud.points) finite += std::isfinite(p.x);
    cfg.num_threads = threads;
    cfg.num_samples = 500;
    {
      const detect::Detector det(cfg);
      detect::Detection d;
      auto m = stage_medians(det, in, repeats, &d);
      const nlohmann::json info = {
          {"points", finite},
          {"points_preprocessed", d.metadata["cloud"]["points_preprocessed"]},
          {"candidates", d.metadata["candidates"]}};
      emit_stage(emit, "tabletop", "gpd", "normals", threads, m["normals"], info,
                 gpd_figure("tabletop-normals", threads));
      emit_stage(emit, "tabletop", "gpd", "preprocess", threads, m["preprocess"], info);
      emit_stage(emit, "tabletop", "gpd", "candidates", threads, m["candidates"], info,
                 gpd_figure("tabletop-candidates", threads));
      emit_stage(emit, "tabletop", "gpd", "total", threads, m["total"], info);
    }
    {
      // The quarter-dome pipeline with the published parameters (500 / 20 /
      // 300) and untrained networks in both stages.
      cfg.pipeline = detect::Pipeline::QuarterDome;
      cfg.classifier_weights = l4;
      cfg.proposal_weights = psn;
      const detect::Detector det(cfg);
      detect::Detection d;
      auto m = stage_medians(det, in, repeats, &d);
      const nlohmann::json info = {
          {"points", finite}, {"points_preprocessed", d.metadata["cloud"]["points_preprocessed"]}};
      for (const char* stage :
           {"preprocess", "crop", "proposal", "push", "encode", "classify", "total"})
        if (m.count(stage)) emit_stage(emit, "tabletop", "qd", stage, threads, m[stage], info);
    }
  }
}

RegisterBenchSuite detect_suite("detect", {30, &run_detect});

}  // namespace
}  // namespace dome::cli
