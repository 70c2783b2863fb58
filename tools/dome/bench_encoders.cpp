// The `encoders` suite of dome bench: candidates/s of every encoder (15ch,
// 12ch, 3ch, 4ch grasp images; crops = the proposal net's crops, samples/s) on
// each thread count, on the GPD krylon fixture (if ../shared is present) and a
// dense synthetic scene.
#include <chrono>
#include <ctime>
#include <functional>

#include "bench_suite.hpp"
#include "dome/bench/encoders_workload.hpp"
#include "dome/detect/gpd_candidates.hpp"
#include "dome/encoders/grasp_image.hpp"

namespace dome::cli {
namespace {

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Process CPU seconds per call of fn (all threads summed): with other jobs on
// the machine this is steadier than wall time; 1 / it is the rate per core.
double cpu_seconds_per_call(const BenchOptions& options, const std::function<void()>& fn) {
  fn();
  const auto start = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  long calls = 0;
  do {
    fn();
    ++calls;
  } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() <
           options.min_seconds);
  return (cpu_seconds() - c0) / calls;
}

// GPD's figures (ANCHORS.md) are for the candidates GPD finds on its own
// preprocessed krylon cloud with 500 samples: hand sets of a few
// orientations each. The same kind of candidates: GPD's cloud (the fixture's
// 3,366 points), 500 seeded samples and Dome's candidate search, which
// reproduces GPD's exactly (docs/detect.md). All of them form the batch.
// nullptr if the fixture is absent.
std::unique_ptr<bench::EncoderWorkload> gpd_candidates_workload(
    const bench::EncoderWorkload& fixture) {
  std::vector<Eigen::Vector3f> p, n;
  for (Eigen::Index i = 0; i < fixture.points.cols(); ++i) {
    p.push_back(fixture.points.col(i));
    n.push_back(fixture.normals.col(i));
  }
  const detect::ProcessedCloud pc = detect::make_processed(p, n, {Eigen::Vector3d::Zero()});
  const detect::DetectorConfig cfg;
  ThreadPool pool(1);
  detect::CandidateStats stats;
  const std::vector<detect::Grasp> grasps =
      detect::gpd_candidates(pc, detect::draw_samples(pc.size(), 500, 1), cfg, pool, &stats);
  if (grasps.empty()) return nullptr;
  auto w = std::make_unique<bench::EncoderWorkload>();
  w->points = fixture.points;
  w->normals = fixture.normals;
  w->cloud = std::make_unique<EncoderCloud>(w->points, w->normals);
  for (const detect::Grasp& g : grasps) w->frames.push_back(g.hand);
  w->scene = "krylon-gpd-candidates";
  w->note = "all " + std::to_string(grasps.size()) + " candidates of " +
            std::to_string(stats.samples) +
            " seeded samples on GPD's preprocessed krylon cloud (Dome's GPD candidate search), "
            "hand sets of several orientations as in GPD's figures";
  return w;
}

void run_encoders(const BenchOptions& options, const BenchEmit& emit) {
  const int batch = options.quick ? 64 : 256;
  std::vector<std::unique_ptr<bench::EncoderWorkload>> scenes;
  if (auto k = bench::krylon_workload(batch)) {
    if (!options.quick)
      if (auto g = gpd_candidates_workload(*k)) scenes.push_back(std::move(g));
    scenes.push_back(std::move(k));
  }
  scenes.push_back(bench::synthetic_workload(batch));
  for (const auto& w : scenes) {
    const int frames = static_cast<int>(w->frames.size());
    for (int threads : options.threads) {
      ThreadPool pool(threads);
      for (GraspImageKind kind : {GraspImageKind::Gpd15, GraspImageKind::Gpd12,
                                  GraspImageKind::Gpd3, GraspImageKind::Qd4}) {
        const GraspImageEncoder enc(kind);
        Tensor t({frames, enc.channels(), 60, 60});
        auto fn = [&] { enc.encode(*w->cloud, w->frames, t, pool); };
        const double s = median_seconds_per_call(options, fn);
        const double cpu = cpu_seconds_per_call(options, fn);
        emit({{"suite", "encoders"},
              {"encoder", grasp_image_kind_name(kind)},
              {"scene", w->scene},
              {"threads", threads},
              {"candidates", frames},
              {"candidates_per_s", frames / s},
              {"candidates_per_cpu_s", frames / cpu},
              {"note", w->note}});
      }
      if (w->samples.empty()) continue;  // no crops for this scene
      const ThreeViewMaps maps(w->proposal, w->points);
      const double build =
          median_seconds_per_call(options, [&] { ThreeViewMaps m(w->proposal, w->points); });
      const int n = options.quick ? 256 : 1024;
      std::vector<Eigen::Vector3d> samples(w->samples.begin(), w->samples.begin() + n);
      Tensor t({n, 3, w->proposal.crop_size, w->proposal.crop_size});
      auto fn = [&] { maps.crop(samples, t, pool); };
      const double s = median_seconds_per_call(options, fn);
      const double cpu = cpu_seconds_per_call(options, fn);
      emit({{"suite", "encoders"},
            {"encoder", "crops"},
            {"scene", w->scene},
            {"threads", threads},
            {"candidates", n},
            {"candidates_per_s", n / s},
            {"candidates_per_cpu_s", n / cpu},
            {"maps_ms", build * 1e3},
            {"note",
             "samples/s of the three 60x60 crops; maps (once per cloud, 1 thread) in maps_ms"}});
    }
  }
}

RegisterBenchSuite encoder_suite("encoders", {20, &run_encoders});

}  // namespace
}  // namespace dome::cli
