// The grasp detector for embedding: built once from a configuration (weight
// files are read and packed once), then detect(cloud) returns the selected
// grasps, best first, with per-stage timings and metadata.
//
//   dome::detect::DetectorConfig cfg;           // GPD's defaults
//   cfg.pipeline = dome::detect::Pipeline::Gpd;  // or QuarterDome
//   dome::detect::Detector detector(cfg);
//   auto input = dome::detect::load_cloud("scene.pcd");
//   dome::detect::Detection d = detector.detect(input);
//
// detect() is const and may be called from several threads at once on one
// shared Detector; each call gets its own thread pool and its own copy of
// the networks (copies share the packed weights), and the results are
// identical to sequential calls (and to any thread count).
#pragma once

#include <memory>
#include <string>

#include "dome/detect/cloud.hpp"
#include "dome/detect/config.hpp"
#include "dome/detect/detection.hpp"
#include "dome/detect/timings.hpp"

namespace dome::detect {

class Detector {
 public:
  // Validates the configuration and loads the weight files it names.
  // Throws dome::Error for bad parameters or weight files.
  explicit Detector(DetectorConfig config);
  ~Detector();
  Detector(Detector&&) noexcept;

  // Preprocesses (crop, voxelize, normals) and detects.
  Detection detect(const InputCloud& cloud, const ProgressFn& progress = {}) const;
  // Detects on a cloud that is already preprocessed.
  Detection detect(const ProcessedCloud& cloud, const ProgressFn& progress = {}) const;

  const DetectorConfig& config() const;
  // "antipodal" or the classifier weight file, with " (untrained)" when the
  // file says it is not trained.
  std::string classifier_name() const;
  std::string proposal_name() const;  // quarter dome only

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace dome::detect
