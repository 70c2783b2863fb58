// The detector's configuration, with GPD's parameter names and defaults
// where GPD has one, and a reader for GPD's .cfg files (`key = value`, #
// comments, vectors as space-separated numbers) so that a GPD user's
// configuration works unchanged. Keys that do not apply to Dome are reported
// as warnings, never as errors.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dome/encoders/geometry.hpp"

namespace dome::detect {

enum class Pipeline { Gpd, QuarterDome };
const char* pipeline_name(Pipeline p);
Pipeline pipeline_from_name(const std::string& name);  // "gpd" or "qd"; throws dome::Error

// An axis-aligned box: min x, max x, min y, max y, min z, max z (GPD's order).
struct Box {
  double v[6] = {-1, 1, -1, 1, -1, 1};
  bool contains(const Eigen::Vector3d& p) const {
    return p.x() >= v[0] && p.x() <= v[1] && p.y() >= v[2] && p.y() <= v[3] && p.z() >= v[4] &&
           p.z() <= v[5];
  }
};

struct DetectorConfig {
  // --- input and preprocessing (GPD: camera_position, workspace, voxelize,
  // voxel_size, remove_outliers, normals_radius)
  std::vector<Eigen::Vector3d> camera_positions = {Eigen::Vector3d::Zero()};
  // Camera orientation in the cloud's frame (columns: image right, image
  // down, viewing direction). The quarter-dome orientations are defined in
  // the camera frame; identity for clouds in the sensor's optical frame.
  Eigen::Matrix3d camera_rotation = Eigen::Matrix3d::Identity();
  Box workspace;
  bool voxelize = true;
  double voxel_size = 0.003;
  bool remove_outliers = false;
  int outlier_neighbors = 50;      // statistical outlier removal: neighbours
  double outlier_std_ratio = 1.0;  // and the standard-deviation multiplier
  double normals_radius = 0.03;
  // Plane fits over the centroids of cells this size (0: over every point,
  // like PCL); see detect/normals.hpp.
  double normals_subsample = 0.006;
  bool use_cloud_normals = false;  // keep normals given in the file instead of estimating

  // --- sampling and threads
  int num_samples = 500;
  uint64_t seed = 1;
  int num_threads = 1;

  // --- GPD candidates
  double nn_radius = 0.01;
  int num_orientations = 8;
  int num_finger_placements = 10;
  std::vector<int> hand_axes = {2};
  bool deepen_hand = true;
  double deepen_step = 0.005;
  HandGeometry hand;
  ImageGeometry image;

  // --- antipodal test
  double friction_coeff = 20;  // friction cone half angle, degrees
  int min_viable = 6;
  double extremal_thresh = 0.003;  // contact band at each side of the closing region (m)

  // --- selection
  double min_aperture = 0.0, max_aperture = 0.085;
  Box workspace_grasps;
  bool filter_approach_direction = false;
  Eigen::Vector3d approach_direction = Eigen::Vector3d::UnitX();
  double approach_thresh_rad = 2.0;
  int min_inliers = 0;  // 0: no clustering
  int num_selected = 100;
  double min_score = 0;  // grasps scoring below are dropped

  // --- pipeline and classifier
  Pipeline pipeline = Pipeline::Gpd;
  std::string classifier_weights;  // native weight file; empty: antipodal classifier
  std::string proposal_weights;    // quarter dome: PSN-196 file; empty: antipodal proposals
  int qd_samples = 500, qd_top_k = 20, qd_subsample = 300;
  // Where the proposal net's cube is centred. Dome's psn-196 was trained on
  // views aimed at the object's centre, so the cube sat on the object;
  // Cloud reproduces that on any scene (the centroid of the preprocessed
  // cloud, camera frame). Weights uses the point recorded in the weight file
  // as it is (the cloud must then lie where the training clouds lay).
  enum class ProposalCentre { Cloud, Weights };
  ProposalCentre proposal_centre = ProposalCentre::Cloud;
  // Opt-in: the networks' convolutions with bfloat16 operands and fp32 sums
  // (NetworkOptions::bf16; AVX-512 BF16 CPUs only, ignored elsewhere).
  bool bf16 = false;

  // Throws dome::Error naming the parameter for out-of-range values.
  void validate() const;
};

// "cloud" / "weights"; throws dome::Error naming the accepted values.
DetectorConfig::ProposalCentre proposal_centre_from_name(const std::string& name);
const char* proposal_centre_name(DetectorConfig::ProposalCentre c);

// Reads a GPD .cfg file into `config` (keys not in the file keep their
// values). hand_geometry_filename / image_geometry_filename, when they name a
// file, are read too (relative to the .cfg's folder). Unknown or ignored keys
// are appended to `warnings`. Throws dome::Error for unreadable files and
// malformed values (naming file, line and key).
void read_gpd_config(const std::string& path, DetectorConfig& config,
                     std::vector<std::string>& warnings);
// The same from text; `name` is used in messages, `dir` to resolve included files.
void parse_gpd_config(const std::string& text, const std::string& name, const std::string& dir,
                      DetectorConfig& config, std::vector<std::string>& warnings);

}  // namespace dome::detect
