#include "dome/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>

#include "dome/detect/antipodal.hpp"
#include "dome/detect/free_list.hpp"
#include "dome/detect/gpd_candidates.hpp"
#include "dome/detect/grid_index.hpp"
#include "dome/detect/preprocess.hpp"
#include "dome/detect/proposal_net.hpp"
#include "dome/detect/quarter_dome.hpp"
#include "dome/detect/selection.hpp"
#include "dome/encoders/cloud.hpp"
#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/proposal_maps.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/kernels/bf16.hpp"
#include "dome/engine/network.hpp"
#include "dome/engine/thread_pool.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::detect {

namespace {

// Networks are not reentrant: each detect() call borrows its own copy.
// Copies share the packed weights, so a copy costs only its workspace, which
// stays allocated in the free list for the next call.
class NetworkPool {
 public:
  NetworkPool(const WeightFile& w, int threads, bool bf16)
      : proto_(std::make_shared<Network>(w.model, w.tensors,
                                         NetworkOptions{threads, active_isa(), bf16})),
        free_([p = proto_] { return std::make_unique<Network>(*p); }) {}
  FreeList<Network>::Lease acquire() { return free_.acquire(); }
  const Network& prototype() const { return *proto_; }

 private:
  std::shared_ptr<Network> proto_;
  FreeList<Network> free_;
};

struct LoadedNet {
  std::string path, name;
  bool trained = false;
  nlohmann::json metadata;
  std::unique_ptr<NetworkPool> pool;  // classifier
  std::unique_ptr<ProposalNet> psn;   // proposal net
};

std::unique_ptr<LoadedNet> load_net(const std::string& path, int threads, bool bf16,
                                    bool proposal) {
  if (path.empty()) return nullptr;
  WeightFile w = WeightFile::read(path);
  auto n = std::make_unique<LoadedNet>();
  n->path = path;
  n->trained = w.trained();
  n->metadata = w.metadata;
  n->name = path + (n->trained ? "" : " (untrained)");
  if (!proposal)
    n->pool = std::make_unique<NetworkPool>(w, threads, bf16);
  else if (models::is_proposal_model(w.model))
    n->psn = std::make_unique<ProposalNet>(w, threads, bf16);
  else
    throw Error("proposal weights '" + path + "': not a psn-196 model");
  return n;
}

// The cloud points (increasing index) that the images of `grasps` can use:
// those in the union of the encoder's region boxes. The encoder cloud is
// sorted and de-duplicated per call, so building it from these instead of the
// whole scene keeps that cost proportional to the candidates; the images are
// the same (a subset in the same order keeps GPD's tie-breaks). The boxes are
// marked as ranges of the grid's sorted order (a difference array), so the
// cost is per grid row, not per point.
std::vector<int> points_for_images(const ProcessedCloud& cloud, const GraspImageEncoder& encoder,
                                   const std::vector<Grasp>& grasps) {
  const GridIndex* grid = cloud.grid();
  std::vector<int> all;
  if (!grid) {
    all.resize(cloud.size());
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  std::vector<int32_t> cover(grid->size() + 1, 0);
  Eigen::Vector3d lo, hi;
  int last_sample = -2;
  for (const Grasp& g : grasps) {
    // 15ch boxes depend on the sample only: consecutive candidates of one
    // hand set share it.
    if (encoder.kind() == GraspImageKind::Gpd15 && g.sample_index >= 0 &&
        g.sample_index == last_sample)
      continue;
    last_sample = g.sample_index;
    encoder.region_box(g.hand, lo, hi);
    grid->for_each_range(lo.cast<float>(), hi.cast<float>(), [&](uint32_t b, uint32_t e) {
      ++cover[b];
      --cover[e];
    });
  }
  std::vector<uint8_t> used(cloud.size(), 0);
  int32_t run = 0;
  for (size_t k = 0; k < grid->size(); ++k) {
    run += cover[k];
    if (run > 0) used[static_cast<size_t>(grid->original()[k])] = 1;
  }
  all.reserve(cloud.size());
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) all.push_back(static_cast<int>(i));
  return all;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

struct Detector::Impl {
  DetectorConfig config;
  std::unique_ptr<LoadedNet> classifier, proposal;
  std::unique_ptr<GraspImageEncoder> encoder;  // for the classifier's images
  // Worker pools kept between calls (one per concurrent call): a pool made
  // per call would start new threads every time, whose per-thread encoder
  // workspaces would be allocated and faulted in again on every call.
  std::unique_ptr<FreeList<ThreadPool>> pools;
  struct ChunkBuffers {
    Tensor chunk, out;
  };
  std::unique_ptr<FreeList<ChunkBuffers>> chunks =
      std::make_unique<FreeList<ChunkBuffers>>([] { return std::make_unique<ChunkBuffers>(); });

  Detection run_gpd(const ProcessedCloud& cloud, ThreadPool& pool,
                    const ProgressFn& progress) const;
  Detection run_qd(const ProcessedCloud& cloud, ThreadPool& pool, const ProgressFn& progress) const;
  void classify(std::vector<Grasp>& grasps, const ProcessedCloud& cloud, Timings& t,
                ThreadPool& pool, const ProgressFn& progress) const;
  std::string classifier_name() const { return classifier ? classifier->name : "antipodal"; }
  // The quarter dome with a proposal net and a classifier: normals are read
  // only by the classifier's images and the grasps' contact counts.
  bool normals_on_demand() const {
    return config.pipeline == Pipeline::QuarterDome && proposal && classifier;
  }
  // The proposal net's view of the cloud: the points in the camera frame and
  // the three height maps (built once per cloud).
  struct ProposalInput {
    Eigen::Matrix3Xf cam;
    std::unique_ptr<ThreeViewMaps> maps;
  };
  ProposalInput proposal_input(const ProcessedCloud& cloud, Detection& d,
                               const ProgressFn& progress) const;
  void propose_with_network(const ProposalInput& in, const std::vector<int>& samples,
                            std::vector<float>& scores, Detection& d, ThreadPool& pool,
                            const ProgressFn& progress) const;
};

Detector::Detector(DetectorConfig config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = std::move(config);
  impl_->pools = std::make_unique<FreeList<ThreadPool>>(
      [n = impl_->config.num_threads] { return std::make_unique<ThreadPool>(n); });
  const DetectorConfig& c = impl_->config;
  const int net_threads = c.num_threads <= 0 ? ThreadPool::hardware_threads() : c.num_threads;
  if (!c.proposal_weights.empty() && c.pipeline != Pipeline::QuarterDome)
    throw Error("proposal weights are only used by the quarter-dome pipeline (--pipeline qd)");
  impl_->classifier = load_net(c.classifier_weights, net_threads, c.bf16, false);
  impl_->proposal = load_net(c.proposal_weights, net_threads, c.bf16, true);
  if (impl_->proposal && impl_->proposal->psn->outputs() != models::kProposalOutputs)
    throw Error("proposal weights '" + c.proposal_weights + "': the net has " +
                std::to_string(impl_->proposal->psn->outputs()) + " outputs, expected " +
                std::to_string(models::kProposalOutputs) + " (one per orientation)");
  if (impl_->classifier) {
    const ModelDesc& m = impl_->classifier->pool->prototype().model();
    const Shape in = m.input;
    if (models::is_proposal_model(m) || in.size() != 3 || in[1] != models::kImageSize)
      throw Error("classifier weights '" + c.classifier_weights + "': model '" + m.name +
                  "' is not a grasp classifier (lenet-15/12/3/4)");
    const int ch = in[0];
    if (c.pipeline == Pipeline::QuarterDome && ch != 4)
      throw Error(
          "classifier weights '" + c.classifier_weights + "': the quarter-dome pipeline needs a " +
          "4-channel classifier (lenet-4), the file has " + std::to_string(ch) + " channels");
    if (c.pipeline == Pipeline::Gpd && ch == 4)
      throw Error(
          "classifier weights '" + c.classifier_weights +
          "': the gpd pipeline needs a 15-, 12- or 3-channel classifier, the file is lenet-4");
    ImageGeometry image = c.image;
    image.num_channels = ch;
    impl_->encoder =
        std::make_unique<GraspImageEncoder>(grasp_image_kind_from_channels(ch), image, c.hand);
  }
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;

const DetectorConfig& Detector::config() const { return impl_->config; }
std::string Detector::classifier_name() const { return impl_->classifier_name(); }
std::string Detector::proposal_name() const {
  return impl_->proposal ? impl_->proposal->name : "antipodal";
}

Detection Detector::detect(const InputCloud& input, const ProgressFn& progress) const {
  const auto start = std::chrono::steady_clock::now();
  Timings pre;
  // The quarter dome with both networks reads normals only near its grasps:
  // they are computed there (run_qd), not for the whole cloud.
  ProcessedCloud cloud =
      preprocess(input, impl_->config, pre, progress, impl_->normals_on_demand());
  Detection d = detect(cloud, progress);
  // Preprocessing stages first, in the order they ran.
  Timings all = pre;
  for (const auto& [name, s] : d.timings.stages) all.add(name, s);
  all.total = seconds_since(start);
  d.timings = all;
  d.metadata["cloud"] = {{"source", input.source},
                         {"points_loaded", input.cloud.size()},
                         {"points_preprocessed", cloud.size()},
                         {"organized", input.cloud.height > 1},
                         {"file_normals", input.has_normals}};
  return d;
}

Detection Detector::detect(const ProcessedCloud& cloud, const ProgressFn& progress) const {
  const auto start = std::chrono::steady_clock::now();
  if (cloud.size() == 0) throw Error("detect: the cloud has no points");
  if (!cloud.index)
    throw Error("detect: the processed cloud has no search index (call build_index)");
  const DetectorConfig& c = impl_->config;
  const auto lease = impl_->pools->acquire();
  ThreadPool& pool = *lease;
  if (!cloud.normals.empty() && cloud.normals.size() != cloud.size())
    throw Error("detect: the processed cloud has " + std::to_string(cloud.normals.size()) +
                " normals for " + std::to_string(cloud.size()) + " points");
  if (cloud.normals.empty() && !impl_->normals_on_demand()) {
    // A cloud preprocessed with deferred normals, run by a pipeline that
    // needs them all.
    ProcessedCloud full = cloud;
    Timings t;
    {
      StageTimer st(t, "normals", progress);
      complete_normals(full, std::vector<uint8_t>(full.size(), 1), c, pool);
    }
    Detection d = detect(full, progress);
    for (const auto& [name, s] : d.timings.stages) t.add(name, s);
    t.total = seconds_since(start);
    d.timings = t;
    return d;
  }
  Detection d = c.pipeline == Pipeline::Gpd ? impl_->run_gpd(cloud, pool, progress)
                                            : impl_->run_qd(cloud, pool, progress);
  d.timings.total = seconds_since(start);
  const bool trained = impl_->classifier ? impl_->classifier->trained : false;
  d.metadata["pipeline"] = pipeline_name(c.pipeline);
  d.metadata["classifier"] = impl_->classifier_name();
  d.metadata["classifier_trained"] =
      impl_->classifier ? nlohmann::json(trained) : nlohmann::json(nullptr);
  if (c.pipeline == Pipeline::QuarterDome) {
    d.metadata["proposal"] = proposal_name();
    d.metadata["proposal_trained"] =
        impl_->proposal ? nlohmann::json(impl_->proposal->trained) : nlohmann::json(nullptr);
  }
  std::string note;
  if (impl_->classifier && !trained)
    note += "classifier weights are UNTRAINED: scores mean nothing. ";
  if (impl_->proposal && !impl_->proposal->trained) note += "proposal weights are UNTRAINED. ";
  if (!impl_->classifier)
    note +=
        "scored by the antipodal test (non-learned): score = mean over the two finger sides of "
        "min(1, viable contacts / min_viable); raw_score = viable contacts on the weaker side. ";
  d.metadata["notes"] = note;
  d.metadata["seed"] = c.seed;
  d.metadata["bf16"] = c.bf16 && active_isa() == Isa::Avx512 && simd::bf16_supported();
  d.metadata["threads"] = pool.size();
  return d;
}

void Detector::Impl::classify(std::vector<Grasp>& grasps, const ProcessedCloud& cloud, Timings& t,
                              ThreadPool& pool, const ProgressFn& progress) const {
  const std::string name = classifier_name();
  if (!classifier) {
    StageTimer st(t, "classify", progress);
    for (auto& g : grasps) {
      const AntipodalResult a{g.left_viable, g.right_viable, 0, 0};
      g.raw_score = std::min(g.left_viable, g.right_viable);
      g.score = a.score(config.min_viable);
      g.weights = name;
    }
    return;
  }
  if (grasps.empty()) return;
  // The grasp images (encoders/) and the classifier, a chunk of candidates
  // at a time so memory stays bounded (a 15-channel image is 216 kB).
  const int n = static_cast<int>(grasps.size()), ch = encoder->channels(),
            size = encoder->image_size();
  std::unique_ptr<EncoderCloud> ecloud;
  {
    StageTimer st(t, "encode", progress);
    const std::vector<int> used = points_for_images(cloud, *encoder, grasps);
    const auto cols = static_cast<Eigen::Index>(used.size());
    Eigen::Matrix3Xf pts(3, cols), nrm(3, cols);
    for (Eigen::Index i = 0; i < cols; ++i) {
      pts.col(i) = cloud.points[static_cast<size_t>(used[static_cast<size_t>(i)])];
      nrm.col(i) = cloud.normals[static_cast<size_t>(used[static_cast<size_t>(i)])];
    }
    ecloud = std::make_unique<EncoderCloud>(pts, nrm, cloud.cameras);
  }
  auto net = classifier->pool->acquire();
  // The image chunk (up to 28 MB) is kept between calls too.
  const auto buffers = chunks->acquire();
  Tensor& out = buffers->out;
  Tensor& chunk = buffers->chunk;
  std::vector<HandFrame> frames;
  // Chunks of up to 16 MB of images (all 300 4-channel images of the quarter
  // dome at once, 77 15-channel ones) but at least 128; results do not
  // depend on the chunk size.
  const size_t image_bytes = sizeof(float) * static_cast<size_t>(ch) * size * size;
  const int kBatch = std::max(128, static_cast<int>((size_t{16} << 20) / image_bytes));
  for (int b = 0; b < n; b += kBatch) {
    const int m = std::min(kBatch, n - b);
    {
      StageTimer st(t, "encode", progress);
      frames.clear();
      for (int i = 0; i < m; ++i) frames.push_back(grasps[static_cast<size_t>(b + i)].hand);
      chunk.resize({m, ch, size, size});
      encoder->encode(*ecloud, frames, chunk, pool);
    }
    StageTimer st(t, "classify", progress);
    net->run(chunk, out);
    for (int i = 0; i < m; ++i) {
      Grasp& g = grasps[static_cast<size_t>(b + i)];
      // GPD's score is logit[1] - logit[0]; its softmax probability is the
      // logistic of that difference.
      g.raw_score = out[static_cast<size_t>(i) * 2 + 1] - out[static_cast<size_t>(i) * 2];
      g.score = 1.0 / (1.0 + std::exp(-g.raw_score));
      g.weights = name;
    }
  }
}

Detector::Impl::ProposalInput Detector::Impl::proposal_input(const ProcessedCloud& cloud,
                                                             Detection& d,
                                                             const ProgressFn& progress) const {
  // The three-view height maps are built in the camera frame (SPEC section
  // 4). Their parameters come from the weight file when it records them (so
  // inference sees what training saw); otherwise the defaults, centred on
  // the cloud.
  const Eigen::Matrix3d Rt = config.camera_rotation.transpose();
  const Eigen::Vector3d eye = config.camera_positions[0];
  const auto cols = static_cast<Eigen::Index>(cloud.size());
  ProposalInput in;
  in.cam.resize(3, cols);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < cols; ++i) {
    const Eigen::Vector3d c = Rt * (cloud.points[static_cast<size_t>(i)].cast<double>() - eye);
    in.cam.col(i) = c.cast<float>();
    centroid += c;
  }
  centroid /= static_cast<double>(std::max<Eigen::Index>(1, cols));
  ProposalEncoderParams params;
  std::string source = "weights";
  if (proposal->metadata.contains("encoder")) {
    params = ProposalEncoderParams::from_json(proposal->metadata["encoder"]);
    if (config.proposal_centre == DetectorConfig::ProposalCentre::Cloud) {
      params.point_of_interest = centroid;
      source = "weights, centred on the cloud's centroid (proposal_centre = cloud)";
    }
  } else {
    params.point_of_interest = centroid;
    source = "default, centred on the cloud (the weight file records no encoder parameters)";
  }
  const Shape shape = proposal->psn->input_shape();
  if (shape.size() != 3 || shape[0] != 3 || shape[1] != params.crop_size ||
      shape[2] != params.crop_size)
    throw Error("proposal weights '" + proposal->path + "': the net takes " +
                shape_to_string(shape) + " but the encoder crops are 3 x " +
                std::to_string(params.crop_size) + "^2");
  d.metadata["proposal_encoder"] = params.to_json();
  d.metadata["proposal_encoder_source"] = source;
  StageTimer st(d.timings, "maps", progress);
  in.maps = std::make_unique<ThreeViewMaps>(params, in.cam);
  d.metadata["points_outside_proposal_cube"] = in.maps->points_outside();
  return in;
}

void Detector::Impl::propose_with_network(const ProposalInput& in, const std::vector<int>& samples,
                                          std::vector<float>& scores, Detection& d,
                                          ThreadPool& pool, const ProgressFn& progress) const {
  // All samples in one call: the net batches them and runs on every thread.
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(samples.size());
  for (int s : samples) pts.push_back(in.cam.col(s).cast<double>());
  std::vector<float> out;
  const CropStats cs = proposal->psn->score(*in.maps, pts, out, pool, d.timings, progress);
  const size_t no = static_cast<size_t>(proposal->psn->outputs());
  for (size_t i = 0; i < samples.size(); ++i)
    for (size_t o = 0; o < no; ++o) scores[i * no + o] = cs.flags[i] ? -1.f : out[i * no + o];
  d.metadata["samples_outside_proposal_cube"] = cs.outside;
}

Detection Detector::Impl::run_gpd(const ProcessedCloud& cloud, ThreadPool& pool,
                                  const ProgressFn& progress) const {
  Detection d;
  std::vector<int> samples;
  {
    StageTimer t(d.timings, "sample", progress);
    samples = draw_samples(cloud.size(), config.num_samples, config.seed);
  }
  std::vector<Grasp> cands;
  CandidateStats stats;
  {
    StageTimer t(d.timings, "candidates", progress);
    cands = gpd_candidates(cloud, samples, config, pool, &stats);
  }
  {
    // GPD filters by aperture and workspace before making images.
    StageTimer t(d.timings, "filter", progress);
    std::vector<Grasp> kept;
    for (auto& g : cands)
      if (aperture_ok(g, config) && workspace_ok(g, config)) kept.push_back(std::move(g));
    cands = std::move(kept);
  }
  const size_t classified = cands.size();
  classify(cands, cloud, d.timings, pool, progress);
  {
    StageTimer t(d.timings, "select", progress);
    d.grasps = select_grasps(std::move(cands), config);
  }
  d.metadata["samples"] = samples.size();
  d.metadata["orientations_tested"] = stats.orientations;
  d.metadata["candidates"] = stats.candidates;
  d.metadata["candidates_after_filter"] = classified;
  return d;
}

Detection Detector::Impl::run_qd(const ProcessedCloud& cloud, ThreadPool& pool,
                                 const ProgressFn& progress) const {
  Detection d;
  ProposalInput pin;
  if (proposal) pin = proposal_input(cloud, d, progress);
  std::vector<int> samples;
  {
    StageTimer t(d.timings, "sample", progress);
    if (!proposal) {
      samples = draw_samples(cloud.size(), config.qd_samples, config.seed);
    } else {
      // The proposal net can only score points inside its cube (a point
      // outside has no crop), so the samples are drawn among those.
      std::vector<int> inside;
      inside.reserve(cloud.size());
      for (Eigen::Index i = 0; i < pin.cam.cols(); ++i)
        if (pin.maps->contains(pin.cam.col(i).cast<double>()))
          inside.push_back(static_cast<int>(i));
      d.metadata["points_inside_proposal_cube"] = inside.size();
      if (inside.empty())
        throw Error(
            "quarter dome: no point of the cloud lies inside the proposal net's cube (" +
            d.metadata["proposal_encoder"].dump() +
            ", camera frame): move the camera or the point of interest, or crop the workspace");
      for (int k : draw_samples(inside.size(), config.qd_samples, config.seed))
        samples.push_back(inside[static_cast<size_t>(k)]);
    }
  }
  const std::vector<Eigen::Matrix3d> orientations = dome_orientations(config.camera_rotation);
  const int n_or = static_cast<int>(orientations.size());
  std::vector<float> scores(samples.size() * orientations.size(), 0.f);
  if (proposal) {
    propose_with_network(pin, samples, scores, d, pool, progress);
  } else {
    StageTimer t(d.timings, "proposal", progress);
    pool.parallel_for(static_cast<int>(samples.size()), [&](int i, int) {
      const auto s = antipodal_orientation_scores(cloud, samples[static_cast<size_t>(i)],
                                                  orientations, config);
      std::copy(s.begin(), s.end(), scores.begin() + static_cast<long>(i) * n_or);
    });
  }
  // Top k per point, then a seeded subsample of all kept (sample, orientation) pairs.
  std::vector<std::pair<int, int>> kept;
  {
    StageTimer t(d.timings, "top_k", progress);
    for (size_t i = 0; i < samples.size(); ++i)
      for (int o : top_k(scores.data() + i * orientations.size(), n_or, config.qd_top_k))
        if (scores[i * orientations.size() + static_cast<size_t>(o)] >= 0)
          kept.emplace_back(static_cast<int>(i), o);
    if (kept.size() > static_cast<size_t>(config.qd_subsample)) {
      std::mt19937_64 rng(config.seed ^ 0x5155415254455244ull);
      for (size_t i = 0; i < static_cast<size_t>(config.qd_subsample); ++i)
        std::swap(kept[i], kept[i + static_cast<size_t>(rng() % (kept.size() - i))]);
      kept.resize(static_cast<size_t>(config.qd_subsample));
      std::sort(kept.begin(), kept.end());
    }
  }
  std::vector<Grasp> cands;
  // Normals on demand: the push places the hands first (it needs points
  // only), then the normals are computed for the points near the placed
  // hands, then the contact counts (the same values as with all normals).
  const bool deferred = cloud.normals.empty();
  ProcessedCloud with_normals;
  {
    std::vector<Grasp> slots(kept.size());
    std::vector<char> ok(kept.size(), 0);
    auto push = [&](bool contacts, const ProcessedCloud& pc) {
      pool.parallel_for(static_cast<int>(kept.size()), [&](int k, int) {
        if (contacts && deferred && !ok[static_cast<size_t>(k)]) return;
        thread_local QdScratch scratch;
        const auto [si, o] = kept[static_cast<size_t>(k)];
        const int s = samples[static_cast<size_t>(si)];
        gather_for_push(pc, s, config.hand, scratch);
        Grasp& g = slots[static_cast<size_t>(k)];
        ok[static_cast<size_t>(k)] = pushed_grasp_local(pc, s, orientations[static_cast<size_t>(o)],
                                                        config, scratch, g, contacts);
        g.orientation_index = o;
      });
    };
    {
      StageTimer t(d.timings, "push", progress);
      push(!deferred, cloud);
    }
    if (deferred) {
      std::vector<Grasp> placed;
      for (size_t k = 0; k < kept.size(); ++k)
        if (ok[k]) placed.push_back(slots[k]);
      std::vector<uint8_t> wanted(cloud.size(), 0);
      for (int i : points_for_images(cloud, *encoder, placed)) wanted[static_cast<size_t>(i)] = 1;
      with_normals = cloud;
      {
        StageTimer tn(d.timings, "normals", progress);
        complete_normals(with_normals, wanted, config, pool);
      }
      d.metadata["normals_computed"] = std::count(wanted.begin(), wanted.end(), uint8_t{1});
      StageTimer t(d.timings, "contacts", progress);
      push(true, with_normals);
    }
    size_t pushed = 0, aperture = 0;
    for (size_t k = 0; k < kept.size(); ++k) {
      if (!ok[k]) continue;
      ++pushed;
      if (!aperture_ok(slots[k], config)) continue;
      ++aperture;
      if (workspace_ok(slots[k], config)) cands.push_back(std::move(slots[k]));
    }
    // Where the kept proposals go: a hand that cannot be placed (it touches
    // the cloud before its closing region holds a point), an aperture outside
    // the limits, a grasp outside the workspace.
    d.metadata["proposals_placed"] = pushed;
    d.metadata["proposals_aperture_ok"] = aperture;
  }
  const size_t classified = cands.size();
  classify(cands, deferred ? with_normals : cloud, d.timings, pool, progress);
  {
    StageTimer t(d.timings, "select", progress);
    d.grasps = select_grasps(std::move(cands), config);
  }
  d.metadata["samples"] = samples.size();
  d.metadata["proposals_kept"] = kept.size();
  d.metadata["candidates_after_filter"] = classified;
  return d;
}

}  // namespace dome::detect
