// The `qd` suite of dome bench: the quarter-dome pipeline alone on the
// synthetic ~100k-point tabletop scene of the `detect` suite (same seed and
// camera), per-stage medians over repeated detections, so that one change to
// the pipeline can be timed quickly against another build in the same run:
//
//   dome bench --json --suite qd --threads 2
//
// Suite "qd": the shipped PSN-196 proposal net + LeNet-4 (untrained ones
// when the shipped files are not found), the published 500 /
// 20 / 300 (pipeline "qd"; "qd-bf16" the same with DetectorConfig::bf16); suite "qd-antipodal": no
// weights, every orientation scored by the antipodal test of the pushed hand (--suite
// qd-antipodal).
#include <algorithm>
#include <map>

#include "bench_suite.hpp"
#include "bench_tabletop.hpp"
#include "dome/detect/detector.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/kernels/bf16.hpp"
#include "dome/models/models.hpp"
#include "dome/sim/depth_camera.hpp"
#include "dome/sim/scene.hpp"
#include "dome/weights/shipped.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

void time_pipeline(const detect::DetectorConfig& cfg, const detect::InputCloud& in,
                   const std::string& name, const std::string& weights, int threads, int repeats,
                   const BenchEmit& emit) {
  const detect::Detector det(cfg);
  det.detect(in);  // warm-up
  std::map<std::string, std::vector<double>> runs;
  detect::Detection last;
  for (int r = 0; r < repeats; ++r) {
    const detect::Detection d = det.detect(in);
    last = d;
    for (const auto& [stage, s] : d.timings.stages) runs[stage].push_back(s);
    runs["total"].push_back(d.timings.total);
  }
  for (const auto& [stage, v] : runs)
    emit({{"suite", "qd"},
          {"pipeline", name},
          {"stage", stage},
          {"threads", threads},
          {"runs", v.size()},
          {"ms", median_of(v) * 1e3},
          {"weights", weights},
          {"samples", last.metadata.value("samples", 0)},
          {"classified", last.metadata.value("candidates_after_filter", 0)}});
}

void run(const BenchOptions& options, const BenchEmit& emit, bool antipodal) {
  const int repeats = options.quick ? 2 : std::max(3, 2 * options.repeats + 1);
  // Dome's shipped, trained psn-196 + lenet-4 when found (trained proposals
  // decide how many grasps reach the classifier), else untrained ones.
  std::string l4, psn, weights = "shipped";
  try {
    l4 = shipped_weights_file("lenet-4-relu");
    psn = shipped_weights_file("psn-196-relu");
  } catch (const Error&) {
    l4 = "/tmp/dome-bench-qd-lenet4.dome";
    psn = "/tmp/dome-bench-qd-psn196.dome";
    random_weights(models::lenet(4, false), 1).write(l4);
    random_weights(models::psn196(false), 1).write(psn);
    weights = "untrained";
  }
  for (int threads : options.threads) {
    detect::DetectorConfig cfg;
    const detect::InputCloud in = tabletop_cloud(cfg);
    cfg.num_threads = threads;
    cfg.pipeline = detect::Pipeline::QuarterDome;
    if (antipodal) {
      time_pipeline(cfg, in, "qd-antipodal", "none", threads, options.quick ? 1 : 3, emit);
    } else {
      cfg.classifier_weights = l4;
      cfg.proposal_weights = psn;
      time_pipeline(cfg, in, "qd", weights, threads, repeats, emit);
      // The opt-in bf16 convolutions, where the CPU has them.
      cfg.bf16 = true;
      if (simd::bf16_supported())
        time_pipeline(cfg, in, "qd-bf16", weights, threads, repeats, emit);
    }
  }
}

void run_qd(const BenchOptions& o, const BenchEmit& e) { run(o, e, false); }
void run_qd_antipodal(const BenchOptions& o, const BenchEmit& e) { run(o, e, true); }

RegisterBenchSuite qd_suite("qd", {31, &run_qd});
RegisterBenchSuite qd_antipodal_suite("qd-antipodal", {32, &run_qd_antipodal});

}  // namespace
}  // namespace dome::cli
