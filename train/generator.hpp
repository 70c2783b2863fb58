// Dome's training-data generator (issue 6; `dome dataset`, docs/training.md).
//
// Objects come from sim/mesh_families.hpp, split by seed into train / val /
// test_instances, plus test_family: every object of one held-out family.
// Each object is seen from `views_per_object` simulated depth views
// (train/views.hpp); each view's cloud goes through the detector's own
// preprocessing, then
//  * GPD's geometric candidates (detect/gpd_candidates.hpp) are labelled
//    against the true mesh (train/ground_truth.hpp) and encoded as 15-, 12-
//    and 3-channel images for lenet-15/12/3;
//  * at other sampled points all 196 quarter-dome orientations are pushed
//    forward until contact with the cloud (detect/quarter_dome.hpp) and
//    labelled: a 196-label row per point for psn-196, and a few of the valid
//    poses (half positives where possible) encoded as 4-channel images for
//    lenet-4.
// Images come from Dome's encoders (encoders/grasp_image.hpp,
// encoders/proposal_maps.hpp), so training sees the images inference sees
// (the proposal maps' float values are rounded to 8 bits on disk, a
// difference of at most half a grey level).
//
// Output: one dataset folder per model under out_dir (lenet-15/, lenet-12/,
// lenet-3/, lenet-4/, psn-196/) in the format tools/training/dataset.py
// reads: manifest.json plus, per chunk, <chunk>.images.u8 (N x 60 x 60 x C
// uint8) and <chunk>.labels.u8 (N, or N x 196). A chunk is a block of
// objects of one split; chunks are generated in parallel and a finished chunk
// (its <chunk>.json marker exists in every output folder) is skipped when the
// generator is run again, so an interrupted run resumes.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/encoders/proposal_maps.hpp"
#include "dome/train/ground_truth.hpp"
#include "dome/train/views.hpp"

namespace dome::train {

constexpr int kGeneratorVersion = 1;

struct GeneratorConfig {
  std::string out_dir;
  std::vector<std::string> outputs = {"lenet-15", "lenet-12", "lenet-3", "lenet-4", "psn-196"};
  // Objects per split.
  int train_objects = 200, val_objects = 20, test_objects = 20, family_objects = 20;
  int views_per_object = 3;
  int objects_per_chunk = 8;
  std::string holdout_family = "mug";
  uint64_t seed = 1;
  int gpd_samples = 25;                 // GPD sample points per view
  int qd_samples = 8;                   // quarter-dome sample points per view
  int qd_grasps_per_sample = 4;         // lenet-4 images per quarter-dome point
  int threads = 2;                      // chunks generated at once
  int segments = 32;                    // mesh resolution of round objects
  std::string gripper = "gpd-default";  // a name recorded in the manifest
  detect::DetectorConfig detector;      // hand, image, preprocessing and candidate parameters
  GroundTruthParams truth;
  ViewParams view;
  // psn-196 input: the three-view height maps in the camera frame; the
  // default point of interest (0, 0, 0.5) is the object centre, as every
  // view's camera looks at it from view.distance = 0.5 m.
  ProposalEncoderParams proposal;
  void validate() const;  // throws dome::Error
  nlohmann::json to_json() const;
};

struct ChunkPlan {
  std::string name, split;
  std::vector<std::pair<std::string, uint64_t>> objects;  // family, seed
};

// The deterministic list of chunks for a configuration.
std::vector<ChunkPlan> plan_chunks(const GeneratorConfig& config);

// Labelled images of one object (all views), per output model.
struct Samples {
  std::vector<uint8_t> images;  // N x S x S x C
  std::vector<uint8_t> labels;  // N or N x 196
  size_t count = 0;
};

struct ObjectStats {
  int views = 0, empty_views = 0;
  size_t gpd_candidates = 0, gpd_positives = 0;
  size_t qd_points = 0, qd_valid = 0, qd_positives = 0;
};

// Generates the samples of one object for the requested outputs (indexed as
// config.outputs).
ObjectStats generate_object(const GeneratorConfig& config, const std::string& family, uint64_t seed,
                            std::vector<Samples>& out);

struct GenerateResult {
  int chunks = 0, skipped = 0;
  double seconds = 0;
};

// Runs every chunk not yet finished, then writes the manifests. `progress`
// (may be empty) is called after each object with (objects done, total).
GenerateResult generate_dataset(const GeneratorConfig& config,
                                const std::function<void(int, int)>& progress = {});

}  // namespace dome::train
