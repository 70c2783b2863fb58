// The `candidates` suite of dome bench: GPD's candidate generation alone, and
// preprocessing, on the inputs of issue 5's targets: krylon.pcd with 500
// samples (Dome's preprocessed cloud and, when the fixture is there, GPD's
// own preprocessed cloud of 3,366 points) and the synthetic ~100k-point
// tabletop scene of the `detect` suite. Shorter than `detect` (no images, no
// networks), so it can be re-run after every change to detect/.
//
//   DOME_SHARED_DIR=../shared dome bench --suite candidates --threads 1,2
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>

#include "bench_suite.hpp"
#include "bench_tabletop.hpp"
#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/preprocess.hpp"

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

// GPD's figures on this machine kind (../shared/design/ANCHORS.md), 1 and 2 threads.
double gpd_seconds(const std::string& what, int threads) {
  static const std::map<std::string, std::pair<double, double>> f = {
      {"krylon-candidates", {0.54, 0.28}},
      {"tabletop-normals", {1.86, 1.14}},
      {"tabletop-candidates", {0.97, 0.59}}};
  const auto it = f.find(what);
  if (it == f.end() || (threads != 1 && threads != 2)) return 0;
  return threads == 1 ? it->second.first : it->second.second;
}

void emit_row(const BenchEmit& emit, const std::string& scene, const std::string& stage,
              int threads, double seconds, nlohmann::json extra, double gpd = 0) {
  nlohmann::json j = {{"suite", "candidates"},
                      {"scene", scene},
                      {"stage", stage},
                      {"threads", threads},
                      {"ms", seconds * 1e3}};
  if (gpd > 0) {
    j["gpd_ms"] = gpd * 1e3;
    j["speedup_vs_gpd"] = seconds > 0 ? gpd / seconds : 0.0;
  }
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  emit(j);
}

// Median per-stage seconds of preprocess() over `repeats` runs after a warm-up.
std::map<std::string, double> preprocess_medians(const detect::InputCloud& in,
                                                 const detect::DetectorConfig& cfg, int repeats,
                                                 detect::ProcessedCloud& out) {
  std::map<std::string, std::vector<double>> runs;
  for (int r = 0; r <= repeats; ++r) {
    detect::Timings t;
    out = detect::preprocess(in, cfg, t);
    if (r == 0) continue;  // warm-up
    double sum = 0;
    for (const auto& [name, s] : t.stages) runs[name].push_back(s), sum += s;
    runs["preprocess"].push_back(sum);
  }
  std::map<std::string, double> m;
  for (auto& [name, v] : runs) m[name] = median(v);
  return m;
}

// Candidate generation for `samples` on `cloud`: median seconds per call.
double time_candidates(const BenchOptions& options, const detect::ProcessedCloud& cloud,
                       const std::vector<int>& samples, const detect::DetectorConfig& cfg,
                       ThreadPool& pool, detect::CandidateStats& st) {
  return median_seconds_per_call(options,
                                 [&] { detect::gpd_candidates(cloud, samples, cfg, pool, &st); });
}

void run_candidates(const BenchOptions& options, const BenchEmit& emit) {
  const int repeats = options.quick ? 1 : std::max(5, options.repeats);
  const std::string krylon = shared_dir() + "/data/gpd/krylon.pcd";
  const std::string gpd_cloud =
      shared_dir() + "/fixtures/gpd-krylon/krylon_preprocessed_normals.f32";
  for (int threads : options.threads) {
    ThreadPool pool(threads);
    if (exists(krylon)) {
      const detect::InputCloud in = detect::load_cloud(krylon);
      detect::DetectorConfig cfg;
      cfg.num_threads = threads;
      cfg.num_samples = 500;
      detect::ProcessedCloud pc;
      const auto pre = preprocess_medians(in, cfg, repeats, pc);
      const std::vector<int> samples = detect::draw_samples(pc.size(), cfg.num_samples, cfg.seed);
      detect::CandidateStats st;
      const double s = time_candidates(options, pc, samples, cfg, pool, st);
      const nlohmann::json info = {{"points", pc.size()}, {"samples", samples.size()}};
      emit_row(emit, "krylon", "preprocess", threads, pre.at("preprocess"), info);
      emit_row(emit, "krylon", "candidates", threads, s,
               {{"points", pc.size()}, {"samples", samples.size()}, {"candidates", st.candidates}},
               gpd_seconds("krylon-candidates", threads));
      if (exists(gpd_cloud)) {
        // GPD's own preprocessed cloud (3,366 points, its duplicates kept), as GPD measured it.
        std::ifstream f(gpd_cloud, std::ios::binary);
        std::vector<float> raw(3366 * 6);
        f.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4));
        std::vector<Eigen::Vector3f> p, n;
        for (size_t i = 0; i < 3366; ++i)
          p.emplace_back(raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]),
              n.emplace_back(raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]);
        const detect::ProcessedCloud g = detect::make_processed(p, n, {Eigen::Vector3d::Zero()});
        const std::vector<int> gs = detect::draw_samples(g.size(), 500, 1);
        const double sg = time_candidates(options, g, gs, cfg, pool, st);
        emit_row(emit, "krylon-gpd-cloud", "candidates", threads, sg,
                 {{"points", g.size()}, {"samples", gs.size()}, {"candidates", st.candidates}},
                 gpd_seconds("krylon-candidates", threads));
      }
    }
    detect::DetectorConfig cfg;
    const detect::InputCloud in = tabletop_cloud(cfg);
    cfg.num_threads = threads;
    cfg.num_samples = 500;
    detect::ProcessedCloud pc;
    const auto pre = preprocess_medians(in, cfg, repeats, pc);
    const std::vector<int> samples = detect::draw_samples(pc.size(), cfg.num_samples, cfg.seed);
    detect::CandidateStats st;
    const double s = time_candidates(options, pc, samples, cfg, pool, st);
    const nlohmann::json info = {{"points_preprocessed", pc.size()}};
    emit_row(emit, "tabletop", "normals", threads, pre.at("normals"), info,
             gpd_seconds("tabletop-normals", threads));
    emit_row(emit, "tabletop", "preprocess", threads, pre.at("preprocess"), info);
    emit_row(emit, "tabletop", "candidates", threads, s,
             {{"points_preprocessed", pc.size()},
              {"samples", samples.size()},
              {"candidates", st.candidates}},
             gpd_seconds("tabletop-candidates", threads));
  }
}

RegisterBenchSuite candidates_suite("candidates", {31, &run_candidates});

}  // namespace
}  // namespace dome::cli
