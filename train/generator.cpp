#include "dome/train/generator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>

#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/detect/quarter_dome.hpp"
#include "dome/detect/selection.hpp"
#include "dome/encoders/cloud.hpp"
#include "dome/encoders/grasp_image.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/thread_pool.hpp"
#include "dome/models/models.hpp"
#include "dome/models/orientations.hpp"

namespace fs = std::filesystem;

namespace dome::train {

namespace {

const char* kSplits[] = {"train", "val", "test_instances", "test_family"};

struct OutputKind {
  bool proposal = false;
  GraspImageKind kind = GraspImageKind::Gpd15;
  int channels = 15;
  bool qd = false;  // images of quarter-dome poses (lenet-4, psn-196)
};

OutputKind output_kind(const std::string& name) {
  if (name == "lenet-15") return {false, GraspImageKind::Gpd15, 15, false};
  if (name == "lenet-12") return {false, GraspImageKind::Gpd12, 12, false};
  if (name == "lenet-3") return {false, GraspImageKind::Gpd3, 3, false};
  if (name == "lenet-4") return {false, GraspImageKind::Qd4, 4, true};
  if (name == "psn-196") return {true, GraspImageKind::Gpd3, 3, true};
  throw Error("dataset: unknown output '" + name +
              "' (outputs: lenet-15, lenet-12, lenet-3, lenet-4, psn-196)");
}

uint64_t mix(uint64_t a, uint64_t b) {
  uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  return x ^ (x >> 29);
}

nlohmann::json hand_json(const HandGeometry& h) {
  return {{"finger_width", h.finger_width},
          {"hand_outer_diameter", h.hand_outer_diameter},
          {"hand_depth", h.hand_depth},
          {"hand_height", h.hand_height},
          {"init_bite", h.init_bite}};
}

// Appends the proposal net's 3-channel crops (HWC, rounded to 8 bits) of
// the sampled points to `out`. The maps are in the camera frame.
void proposal_images(const ProposalEncoderParams& params, const detect::ProcessedCloud& cloud,
                     const detect::DetectorConfig& cfg, const std::vector<int>& samples,
                     std::vector<uint8_t>& out) {
  if (samples.empty()) return;
  const Eigen::Matrix3d Rt = cfg.camera_rotation.transpose();
  const Eigen::Vector3d eye = cfg.camera_positions.at(0);
  Eigen::Matrix3Xf P(3, static_cast<long>(cloud.size()));
  for (size_t i = 0; i < cloud.size(); ++i)
    P.col(static_cast<long>(i)) = (Rt * (cloud.points[i].cast<double>() - eye)).cast<float>();
  const ThreeViewMaps maps(params, P);
  std::vector<Eigen::Vector3d> centres;
  for (int s : samples) centres.push_back(P.col(s).cast<double>());
  const int S = params.crop_size;
  Tensor batch({static_cast<int>(samples.size()), 3, S, S});
  maps.crop(centres, batch, 1);
  const size_t plane = static_cast<size_t>(S) * S;
  for (size_t n = 0; n < samples.size(); ++n) {
    const float* item = batch.item(static_cast<int>(n));
    for (size_t px = 0; px < plane; ++px)
      for (size_t c = 0; c < 3; ++c)
        out.push_back(
            static_cast<uint8_t>(std::clamp(std::lround(item[c * plane + px]), 0L, 255L)));
  }
}

// Appends the encoder's HWC bytes of each frame to `out`.
void encode_into(const GraspImageKind kind, const detect::DetectorConfig& cfg,
                 const EncoderCloud& cloud, const std::vector<HandFrame>& frames,
                 std::vector<uint8_t>& out) {
  if (frames.empty()) return;
  ImageGeometry image = cfg.image;
  image.num_channels = grasp_image_channels(kind);
  const GraspImageEncoder enc(kind, image, cfg.hand);
  const int S = image.image_size, C = enc.channels();
  Tensor batch({static_cast<int>(frames.size()), C, S, S});
  std::vector<cv::Mat> mats;
  enc.encode(cloud, frames, batch, 1, &mats);
  const size_t bytes = static_cast<size_t>(S) * S * C;
  for (const cv::Mat& m : mats) {
    if (!m.isContinuous() || m.total() * m.elemSize() != bytes)
      throw Error("dataset: the encoder returned an image of unexpected layout");
    out.insert(out.end(), m.data, m.data + bytes);
  }
}

}  // namespace

void GeneratorConfig::validate() const {
  if (out_dir.empty()) throw Error("dataset: no output folder");
  if (outputs.empty()) throw Error("dataset: no outputs requested");
  for (const auto& o : outputs) output_kind(o);  // throws for unknown names
  proposal.validate();
  if (train_objects < 1 || val_objects < 1 || test_objects < 0 || family_objects < 0)
    throw Error("dataset: need at least one train and one val object");
  if (views_per_object < 1 || views_per_object > 100)
    throw Error("dataset: views per object must be in 1..100");
  if (objects_per_chunk < 1) throw Error("dataset: objects per chunk must be >= 1");
  if (gpd_samples < 0 || qd_samples < 0 || qd_grasps_per_sample < 0)
    throw Error("dataset: sample counts must be >= 0");
  if (threads < 1 || threads > 256) throw Error("dataset: threads must be in 1..256");
  sim::check_family(holdout_family);
  detector.validate();
  truth.validate();
  view.validate();
}

nlohmann::json GeneratorConfig::to_json() const {
  const detect::DetectorConfig& d = detector;
  return {{"outputs", outputs},
          {"objects",
           {{"train", train_objects},
            {"val", val_objects},
            {"test_instances", test_objects},
            {"test_family", family_objects}}},
          {"views_per_object", views_per_object},
          {"objects_per_chunk", objects_per_chunk},
          {"holdout_family", holdout_family},
          {"seed", seed},
          {"gpd_samples_per_view", gpd_samples},
          {"qd_samples_per_view", qd_samples},
          {"qd_grasps_per_sample", qd_grasps_per_sample},
          {"segments", segments},
          {"gripper", gripper},
          {"detector",
           {{"voxel_size", d.voxel_size},
            {"normals_radius", d.normals_radius},
            {"nn_radius", d.nn_radius},
            {"num_orientations", d.num_orientations},
            {"num_finger_placements", d.num_finger_placements},
            {"deepen_step", d.deepen_step},
            {"min_aperture", d.min_aperture},
            {"max_aperture", d.max_aperture}}},
          {"ground_truth",
           {{"friction_coeff_deg", truth.antipodal.friction_coeff_deg},
            {"min_viable", truth.antipodal.min_viable},
            {"extremal_thresh", truth.antipodal.extremal_thresh},
            {"palm_depth", truth.palm_depth},
            {"contact_tolerance", truth.contact_tolerance},
            {"point_spacing", truth.point_spacing},
            {"perturbations", truth.perturbations},
            {"max_rotation_deg", truth.max_rotation_deg},
            {"max_translation", truth.max_translation}}},
          {"views",
           {{"distance", view.distance},
            {"sigma_at_1m", view.sigma_at_1m},
            {"quantization_at_1m", view.quantization_at_1m},
            {"max_incidence_deg", view.max_incidence_deg},
            {"width", view.width},
            {"height", view.height},
            {"horizontal_fov_deg", view.horizontal_fov_deg},
            {"table", view.table}}}};
}

std::vector<ChunkPlan> plan_chunks(const GeneratorConfig& c) {
  std::vector<std::string> families;
  for (const auto& f : sim::object_families())
    if (f != c.holdout_family) families.push_back(f);
  const int counts[] = {c.train_objects, c.val_objects, c.test_objects, c.family_objects};
  std::vector<ChunkPlan> plans;
  for (int s = 0; s < 4; ++s) {
    for (int first = 0, k = 0; first < counts[s]; first += c.objects_per_chunk, ++k) {
      ChunkPlan p;
      p.split = kSplits[s];
      char name[64];
      std::snprintf(name, sizeof name, "%s-%04d", kSplits[s], k);
      p.name = name;
      for (int i = first; i < std::min(counts[s], first + c.objects_per_chunk); ++i) {
        // Training families in turn (balanced); the held-out family for
        // test_family. Seeds differ between splits, so no instance is shared.
        const std::string family =
            s == 3 ? c.holdout_family : families[static_cast<size_t>(i) % families.size()];
        p.objects.emplace_back(
            family, mix(mix(c.seed, static_cast<uint64_t>(s) + 1), static_cast<uint64_t>(i)));
      }
      plans.push_back(std::move(p));
    }
  }
  return plans;
}

ObjectStats generate_object(const GeneratorConfig& c, const std::string& family, uint64_t seed,
                            std::vector<Samples>& out) {
  ObjectStats st;
  out.assign(c.outputs.size(), Samples{});
  std::vector<OutputKind> kinds;
  for (const auto& o : c.outputs) kinds.push_back(output_kind(o));
  bool want_gpd = false, want_qd = false;
  for (const auto& k : kinds) (k.qd ? want_qd : want_gpd) = true;

  const sim::MeshObject object = sim::make_object(
      family, seed, sim::SizeRange::for_hand(c.detector.hand, c.detector.max_aperture), c.segments);
  std::optional<double> table_z;
  const sim::MeshObject posed = pose_object(object, c.view, seed, &table_z);
  const GroundTruth truth(posed, table_z, c.detector.hand, c.truth, seed);
  ThreadPool pool(1);
  const int n_or = models::kDomeOrientations;

  for (int v = 0; v < c.views_per_object; ++v) {
    ++st.views;
    const SimulatedView view = render_view(object, c.view, seed, v);
    detect::DetectorConfig cfg = view_config(view, c.detector);
    cfg.num_threads = 1;
    if (view.rendered_points < 30) {
      ++st.empty_views;
      continue;
    }
    detect::ProcessedCloud cloud;
    try {
      detect::Timings t;
      cloud = detect::preprocess(view.input, cfg, t);
    } catch (const Error&) {
      ++st.empty_views;  // nothing left in the workspace
      continue;
    }
    if (cloud.size() < 10) {
      ++st.empty_views;
      continue;
    }
    Eigen::Matrix3Xf P(3, static_cast<long>(cloud.size())), N(3, static_cast<long>(cloud.size()));
    for (size_t i = 0; i < cloud.size(); ++i) {
      P.col(static_cast<long>(i)) = cloud.points[i];
      N.col(static_cast<long>(i)) = cloud.normals[i];
    }
    const EncoderCloud enc_cloud(P, N, cloud.cameras);
    const uint64_t vseed = mix(seed, static_cast<uint64_t>(v) + 101);

    if (want_gpd && c.gpd_samples > 0) {
      const std::vector<int> samples = detect::draw_samples(cloud.size(), c.gpd_samples, vseed);
      std::vector<detect::Grasp> cands = detect::gpd_candidates(cloud, samples, cfg, pool);
      std::vector<HandFrame> frames;
      std::vector<uint8_t> labels;
      for (size_t i = 0; i < cands.size(); ++i) {
        if (!detect::aperture_ok(cands[i], cfg) || !detect::workspace_ok(cands[i], cfg)) continue;
        const GraspLabel l = truth.label(cands[i].hand, mix(vseed, i));
        frames.push_back(cands[i].hand);
        labels.push_back(l.positive ? 1 : 0);
        st.gpd_positives += l.positive;
      }
      st.gpd_candidates += frames.size();
      for (size_t k = 0; k < kinds.size(); ++k) {
        if (kinds[k].qd) continue;
        encode_into(kinds[k].kind, cfg, enc_cloud, frames, out[k].images);
        out[k].labels.insert(out[k].labels.end(), labels.begin(), labels.end());
        out[k].count += frames.size();
      }
    }

    if (want_qd && c.qd_samples > 0) {
      const std::vector<int> samples =
          detect::draw_samples(cloud.size(), c.qd_samples, mix(vseed, 0x7164));
      const std::vector<Eigen::Matrix3d> orientations =
          detect::dome_orientations(cfg.camera_rotation);
      std::vector<uint8_t> rows(samples.size() * static_cast<size_t>(n_or), 0);
      std::vector<HandFrame> frames4;
      std::vector<uint8_t> labels4;
      std::vector<int> nbh;
      std::vector<float> d2;
      std::mt19937_64 pick(mix(vseed, 0x6c34));
      for (size_t si = 0; si < samples.size(); ++si) {
        const int s = samples[si];
        cloud.radius_search(cloud.points[static_cast<size_t>(s)], detect::hand_reach(cfg.hand), nbh,
                            d2);
        std::vector<std::pair<HandFrame, bool>> valid;
        for (int o = 0; o < n_or; ++o) {
          detect::Grasp g;
          if (!detect::pushed_grasp(cloud, s, nbh, orientations[static_cast<size_t>(o)], cfg, g))
            continue;
          if (!detect::aperture_ok(g, cfg) || !detect::workspace_ok(g, cfg)) continue;
          const GraspLabel l = truth.label(g.hand, mix(vseed, si * 1000 + static_cast<size_t>(o)));
          rows[si * static_cast<size_t>(n_or) + static_cast<size_t>(o)] = l.positive;
          valid.emplace_back(g.hand, l.positive);
          st.qd_positives += l.positive;
        }
        st.qd_valid += valid.size();
        // lenet-4: up to half positives, the rest negatives, drawn at random.
        std::vector<size_t> pos, neg;
        for (size_t i = 0; i < valid.size(); ++i) (valid[i].second ? pos : neg).push_back(i);
        std::shuffle(pos.begin(), pos.end(), pick);
        std::shuffle(neg.begin(), neg.end(), pick);
        const size_t k = static_cast<size_t>(c.qd_grasps_per_sample);
        const size_t np = std::min(pos.size(), (k + 1) / 2), nn = std::min(neg.size(), k - np);
        for (size_t i = 0; i < np; ++i)
          frames4.push_back(valid[pos[i]].first), labels4.push_back(1);
        for (size_t i = 0; i < nn; ++i)
          frames4.push_back(valid[neg[i]].first), labels4.push_back(0);
      }
      st.qd_points += samples.size();
      for (size_t k = 0; k < kinds.size(); ++k) {
        if (!kinds[k].qd) continue;
        if (kinds[k].proposal) {
          std::vector<uint8_t> imgs;
          proposal_images(c.proposal, cloud, cfg, samples, imgs);
          const size_t S = static_cast<size_t>(c.proposal.crop_size);
          if (imgs.size() != samples.size() * S * S * 3)
            throw Error("dataset: the proposal encoder returned the wrong number of bytes");
          out[k].images.insert(out[k].images.end(), imgs.begin(), imgs.end());
          out[k].labels.insert(out[k].labels.end(), rows.begin(), rows.end());
          out[k].count += samples.size();
        } else {
          encode_into(kinds[k].kind, cfg, enc_cloud, frames4, out[k].images);
          out[k].labels.insert(out[k].labels.end(), labels4.begin(), labels4.end());
          out[k].count += frames4.size();
        }
      }
    }
  }
  return st;
}

namespace {

void write_file(const fs::path& path, const std::vector<uint8_t>& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw Error("dataset: cannot write " + tmp.string());
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    if (!f) throw Error("dataset: write failed: " + tmp.string());
  }
  fs::rename(tmp, path);
}

void write_json(const fs::path& path, const nlohmann::json& j) {
  const std::string s = j.dump(1);
  write_file(path, std::vector<uint8_t>(s.begin(), s.end()));
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream f(path);
  if (!f) throw Error("dataset: cannot read " + path.string());
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    throw Error("dataset: " + path.string() + " is not valid JSON (" + e.what() +
                "); delete it to regenerate the chunk");
  }
}

bool chunk_done(const GeneratorConfig& c, const ChunkPlan& p) {
  for (const auto& o : c.outputs)
    if (!fs::exists(fs::path(c.out_dir) / o / (p.name + ".json"))) return false;
  return true;
}

void run_chunk(const GeneratorConfig& c, const ChunkPlan& p, std::atomic<int>& done, int total,
               const std::function<void(int, int)>& progress, std::mutex& mutex) {
  std::vector<Samples> all(c.outputs.size());
  nlohmann::json objects = nlohmann::json::array();
  ObjectStats sum;
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [family, seed] : p.objects) {
    std::vector<Samples> one;
    const ObjectStats st = generate_object(c, family, seed, one);
    for (size_t k = 0; k < all.size(); ++k) {
      all[k].images.insert(all[k].images.end(), one[k].images.begin(), one[k].images.end());
      all[k].labels.insert(all[k].labels.end(), one[k].labels.begin(), one[k].labels.end());
      all[k].count += one[k].count;
    }
    objects.push_back({{"family", family}, {"seed", seed}});
    sum.views += st.views;
    sum.empty_views += st.empty_views;
    sum.gpd_candidates += st.gpd_candidates;
    sum.gpd_positives += st.gpd_positives;
    sum.qd_points += st.qd_points;
    sum.qd_valid += st.qd_valid;
    sum.qd_positives += st.qd_positives;
    const int d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(d, total);
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (size_t k = 0; k < c.outputs.size(); ++k) {
    const fs::path dir = fs::path(c.out_dir) / c.outputs[k];
    size_t positives = 0;
    for (uint8_t b : all[k].labels) positives += b;
    write_file(dir / (p.name + ".images.u8"), all[k].images);
    write_file(dir / (p.name + ".labels.u8"), all[k].labels);
    // The marker last: its presence means the chunk is complete.
    write_json(dir / (p.name + ".json"), {{"name", p.name},
                                          {"split", p.split},
                                          {"count", all[k].count},
                                          {"positives", positives},
                                          {"objects", objects},
                                          {"seconds", seconds},
                                          {"stats",
                                           {{"views", sum.views},
                                            {"empty_views", sum.empty_views},
                                            {"gpd_candidates", sum.gpd_candidates},
                                            {"gpd_positives", sum.gpd_positives},
                                            {"qd_points", sum.qd_points},
                                            {"qd_valid_poses", sum.qd_valid},
                                            {"qd_positive_poses", sum.qd_positives}}}});
  }
}

void write_manifests(const GeneratorConfig& c, const std::vector<ChunkPlan>& plans) {
  for (const auto& o : c.outputs) {
    const OutputKind k = output_kind(o);
    const fs::path dir = fs::path(c.out_dir) / o;
    nlohmann::json chunks = nlohmann::json::array(), splits = nlohmann::json::object();
    size_t total = 0;
    double seconds = 0;
    for (const auto& p : plans) {
      nlohmann::json ch = read_json(dir / (p.name + ".json"));
      const size_t n = ch.at("count"), pos = ch.at("positives");
      seconds += ch.value("seconds", 0.0);
      auto& s = splits[p.split];
      if (s.is_null()) s = {{"count", 0}, {"positives", 0}, {"objects", 0}};
      s["count"] = s.value("count", size_t{0}) + n;
      s["positives"] = s.value("positives", size_t{0}) + pos;
      s["objects"] = s.value("objects", size_t{0}) + p.objects.size();
      total += n;
      chunks.push_back({{"name", p.name}, {"split", p.split}, {"count", n}, {"positives", pos}});
    }
    const int per_label = k.proposal ? models::kDomeOrientations : 1;
    for (auto& [name, s] : splits.items()) {
      const double labels = static_cast<double>(s["count"].get<size_t>()) * per_label;
      s["positive_fraction"] = labels > 0 ? s["positives"].get<size_t>() / labels : 0.0;
    }
    std::vector<std::string> families;
    for (const auto& f : sim::object_families())
      if (f != c.holdout_family) families.push_back(f);
    const int S = c.detector.image.image_size;
    nlohmann::json m = {
        {"format", "dome-dataset"},
        {"version", 1},
        {"kind", k.proposal ? "proposal" : "classifier"},
        {"model", o},
        {"channels", k.channels},
        {"image_size", S},
        {"outputs", k.proposal ? models::kDomeOrientations : 2},
        {"shapes",
         {{"images", {total, S, S, k.channels}},
          {"labels", k.proposal ? nlohmann::json({total, models::kDomeOrientations})
                                : nlohmann::json({total})}}},
        {"splits", splits},
        {"label_balance", "splits.*.positive_fraction: positive labels / labels"},
        {"chunks", chunks},
        {"seeds", {{"base", c.seed}, {"objects", "per chunk file: <chunk>.json objects[].seed"}}},
        {"families", {{"train", families}, {"held_out", c.holdout_family}}},
        {"generator",
         {{"name", "dome dataset"},
          {"version", kGeneratorVersion},
          {"cpu_seconds", seconds},
          {"config", c.to_json()}}},
        {"encoder", k.proposal ? c.proposal.to_json()
                               : nlohmann::json{{"kind", grasp_image_kind_name(k.kind)},
                                                {"channels", k.channels},
                                                {"image_size", S},
                                                {"volume_width", c.detector.image.volume_width},
                                                {"volume_depth", c.detector.image.volume_depth},
                                                {"volume_height", c.detector.image.volume_height}}},
        {"hand_geometry", hand_json(c.detector.hand)},
        {"gripper", c.gripper}};
    if (k.proposal) m["orientations"] = "models/orientations.hpp, version 1 (196)";
    write_json(dir / "manifest.json", m);
  }
}

}  // namespace

GenerateResult generate_dataset(const GeneratorConfig& c,
                                const std::function<void(int, int)>& progress) {
  c.validate();
  const auto start = std::chrono::steady_clock::now();
  for (const auto& o : c.outputs) fs::create_directories(fs::path(c.out_dir) / o);
  // Resuming is only sound with the same configuration: the first run
  // records it, later runs must match (outputs may differ: each output
  // folder has its own chunk markers).
  nlohmann::json config = c.to_json();
  config.erase("outputs");
  const fs::path record = fs::path(c.out_dir) / "generator.json";
  if (fs::exists(record)) {
    if (read_json(record) != config)
      throw Error("dataset: " + c.out_dir +
                  " was generated with a different configuration (generator.json); use another "
                  "--out or delete the folder");
  } else {
    write_json(record, config);
  }
  const std::vector<ChunkPlan> plans = plan_chunks(c);
  std::vector<const ChunkPlan*> todo;
  int total = 0, already = 0;
  for (const auto& p : plans) {
    total += static_cast<int>(p.objects.size());
    if (chunk_done(c, p))
      already += static_cast<int>(p.objects.size());
    else
      todo.push_back(&p);
  }
  GenerateResult r;
  r.skipped = static_cast<int>(plans.size() - todo.size());
  std::atomic<int> done{already};
  std::mutex mutex;
  if (progress) progress(already, total);
  ThreadPool pool(c.threads);
  std::vector<std::string> errors(todo.size());
  pool.parallel_for(static_cast<int>(todo.size()), [&](int i, int) {
    try {
      run_chunk(c, *todo[static_cast<size_t>(i)], done, total, progress, mutex);
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(i)] = todo[static_cast<size_t>(i)]->name + ": " + e.what();
    }
  });
  for (const auto& e : errors)
    if (!e.empty()) throw Error("dataset: chunk " + e);
  r.chunks = static_cast<int>(todo.size());
  write_manifests(c, plans);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace dome::train
