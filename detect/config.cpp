#include "dome/detect/config.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "dome/engine/error.hpp"

namespace dome::detect {

const char* pipeline_name(Pipeline p) { return p == Pipeline::Gpd ? "gpd" : "qd"; }

Pipeline pipeline_from_name(const std::string& name) {
  if (name == "gpd") return Pipeline::Gpd;
  if (name == "qd" || name == "quarter-dome") return Pipeline::QuarterDome;
  throw Error("unknown pipeline '" + name + "' (expected gpd or qd)");
}

DetectorConfig::ProposalCentre proposal_centre_from_name(const std::string& name) {
  if (name == "cloud") return DetectorConfig::ProposalCentre::Cloud;
  if (name == "weights") return DetectorConfig::ProposalCentre::Weights;
  throw Error("unknown proposal centre '" + name + "' (expected cloud or weights)");
}

const char* proposal_centre_name(DetectorConfig::ProposalCentre c) {
  return c == DetectorConfig::ProposalCentre::Cloud ? "cloud" : "weights";
}

namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw Error("detector config: " + what);
}

void check_box(const Box& b, const char* name) {
  for (double x : b.v) check(std::isfinite(x), std::string(name) + " must be finite");
  check(
      b.v[0] <= b.v[1] && b.v[2] <= b.v[3] && b.v[4] <= b.v[5],
      std::string(name) + " needs min <= max on every axis (order: xmin xmax ymin ymax zmin zmax)");
}

}  // namespace

void DetectorConfig::validate() const {
  check(!camera_positions.empty(), "at least one camera position is needed");
  for (const auto& c : camera_positions) check(c.allFinite(), "camera positions must be finite");
  check(camera_rotation.allFinite() &&
            (camera_rotation.transpose() * camera_rotation - Eigen::Matrix3d::Identity()).norm() <
                1e-3,
        "camera_rotation must be a rotation matrix");
  check_box(workspace, "workspace");
  check_box(workspace_grasps, "workspace_grasps");
  check(!voxelize || (voxel_size > 0 && voxel_size < 1), "voxel_size must be in (0, 1) m");
  check(normals_radius > 0 && normals_radius < 1, "normals_radius must be in (0, 1) m");
  check(normals_subsample >= 0 && normals_subsample < normals_radius,
        "normals_subsample must be in [0, normals_radius)");
  check(outlier_neighbors > 0 && outlier_std_ratio > 0, "outlier parameters must be positive");
  check(num_samples > 0 && num_samples <= 1000000, "num_samples must be in 1..1000000");
  check(num_threads >= 0 && num_threads <= 1024, "num_threads must be in 0..1024 (0: all cores)");
  check(nn_radius > 0 && nn_radius < 1, "nn_radius must be in (0, 1) m");
  check(num_orientations > 0 && num_orientations <= 360, "num_orientations must be in 1..360");
  check(num_finger_placements >= 1 && num_finger_placements <= 1000,
        "num_finger_placements must be in 1..1000");
  check(!hand_axes.empty(), "hand_axes needs at least one axis");
  for (int a : hand_axes) check(a >= 0 && a <= 2, "hand_axes entries must be 0, 1 or 2");
  check(deepen_step > 0, "deepen_step must be positive");
  hand.validate();
  check(friction_coeff > 0 && friction_coeff < 90, "friction_coeff must be in (0, 90) degrees");
  check(min_viable >= 1, "min_viable must be >= 1");
  check(extremal_thresh > 0, "extremal_thresh must be positive");
  check(min_aperture >= 0 && max_aperture >= min_aperture,
        "need 0 <= min_aperture <= max_aperture");
  check(approach_direction.allFinite() && approach_direction.norm() > 0,
        "direction must be a non-zero vector");
  check(min_inliers >= 0, "min_inliers must be >= 0");
  check(num_selected >= 1, "num_selected must be >= 1");
  check(qd_samples >= 1 && qd_top_k >= 1 && qd_top_k <= 196 && qd_subsample >= 1,
        "quarter dome: samples >= 1, 1 <= top_k <= 196, subsample >= 1");
}

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<double> numbers(const std::string& value, const std::string& where) {
  std::istringstream is(value);
  std::vector<double> out;
  std::string tok;
  while (is >> tok) {
    size_t used = 0;
    double d = 0;
    try {
      d = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(d))
      throw Error(where + ": '" + tok + "' is not a number");
    out.push_back(d);
  }
  if (out.empty()) throw Error(where + ": expected a number");
  return out;
}

}  // namespace

void parse_gpd_config(const std::string& text, const std::string& name, const std::string& dir,
                      DetectorConfig& c, std::vector<std::string>& warnings) {
  // Keys GPD has that have no meaning for Dome (visualisation, GPU device,
  // Caffe/OpenVINO model files): accepted silently.
  static const std::set<std::string> kIgnored = {"plot_normals",
                                                 "plot_samples",
                                                 "plot_candidates",
                                                 "plot_filtered_candidates",
                                                 "plot_valid_grasps",
                                                 "plot_clustered_grasps",
                                                 "plot_selected_grasps",
                                                 "plot_all_grasps",
                                                 "plot_filtered_grasps",
                                                 "plot_clusters",
                                                 "plot_samples_sets",
                                                 "device",
                                                 "batch_size",
                                                 "model_file",
                                                 "remove_plane_before_image_calculation",
                                                 "refine_normals_k",
                                                 "sample_above_plane",
                                                 "centered_at_origin",
                                                 "cloud_is_organized"};
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::string hand_file, image_file;
  while (std::getline(in, line)) {
    ++lineno;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const size_t eq = line.find('=');
    const std::string where = name + ":" + std::to_string(lineno);
    if (eq == std::string::npos)
      throw Error(where + ": expected 'key = value', got '" + line + "'");
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    const std::string kw = where + " (" + key + ")";
    auto num = [&] {
      auto v = numbers(value, kw);
      if (v.size() != 1) throw Error(kw + ": expected one number, got " + std::to_string(v.size()));
      return v[0];
    };
    auto integer = [&] {
      const double d = num();
      if (d != std::floor(d) || std::fabs(d) > 1e9) throw Error(kw + ": expected an integer");
      return static_cast<int>(d);
    };
    auto box = [&](Box& b) {
      auto v = numbers(value, kw);
      if (v.size() != 6) throw Error(kw + ": expected 6 numbers (xmin xmax ymin ymax zmin zmax)");
      for (int i = 0; i < 6; ++i) b.v[i] = v[static_cast<size_t>(i)];
    };
    auto vec3 = [&] {
      auto v = numbers(value, kw);
      if (v.size() != 3) throw Error(kw + ": expected 3 numbers");
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    if (key == "camera_position") {
      // GPD gives one camera; several (3 numbers each) are accepted too.
      auto v = numbers(value, kw);
      if (v.size() % 3 != 0) throw Error(kw + ": expected 3 numbers per camera");
      c.camera_positions.clear();
      for (size_t i = 0; i < v.size(); i += 3)
        c.camera_positions.emplace_back(v[i], v[i + 1], v[i + 2]);
    } else if (key == "workspace") {
      box(c.workspace);
    } else if (key == "proposal_centre") {
      try {
        c.proposal_centre = proposal_centre_from_name(value);
      } catch (const Error& e) {
        throw Error(kw + ": " + e.what());
      }
    } else if (key == "workspace_grasps") {
      box(c.workspace_grasps);
    } else if (key == "voxelize") {
      c.voxelize = integer() != 0;
    } else if (key == "voxel_size") {
      c.voxel_size = num();
    } else if (key == "remove_outliers") {
      c.remove_outliers = integer() != 0;
    } else if (key == "normals_radius") {
      c.normals_radius = num();
    } else if (key == "num_samples") {
      c.num_samples = integer();
    } else if (key == "num_threads") {
      c.num_threads = integer();
    } else if (key == "nn_radius") {
      c.nn_radius = num();
    } else if (key == "num_orientations") {
      c.num_orientations = integer();
    } else if (key == "num_finger_placements") {
      c.num_finger_placements = integer();
    } else if (key == "hand_axes") {
      c.hand_axes.clear();
      for (double d : numbers(value, kw)) c.hand_axes.push_back(static_cast<int>(d));
    } else if (key == "deepen_hand") {
      c.deepen_hand = integer() != 0;
    } else if (key == "friction_coeff") {
      c.friction_coeff = num();
    } else if (key == "min_viable") {
      c.min_viable = integer();
    } else if (key == "min_aperture") {
      c.min_aperture = num();
    } else if (key == "max_aperture") {
      c.max_aperture = num();
    } else if (key == "filter_approach_direction") {
      c.filter_approach_direction = integer() != 0;
    } else if (key == "direction") {
      c.approach_direction = vec3();
    } else if (key == "thresh_rad") {
      c.approach_thresh_rad = num();
    } else if (key == "min_inliers") {
      c.min_inliers = integer();
    } else if (key == "num_selected") {
      c.num_selected = integer();
    } else if (key == "finger_width") {
      c.hand.finger_width = num();
    } else if (key == "hand_outer_diameter") {
      c.hand.hand_outer_diameter = num();
    } else if (key == "hand_depth") {
      c.hand.hand_depth = num();
    } else if (key == "hand_height") {
      c.hand.hand_height = num();
    } else if (key == "init_bite") {
      c.hand.init_bite = num();
    } else if (key == "volume_width") {
      c.image.volume_width = num();
    } else if (key == "volume_depth") {
      c.image.volume_depth = num();
    } else if (key == "volume_height") {
      c.image.volume_height = num();
    } else if (key == "image_size") {
      c.image.image_size = integer();
    } else if (key == "image_num_channels") {
      c.image.num_channels = integer();
    } else if (key == "hand_geometry_filename") {
      hand_file = value;
    } else if (key == "image_geometry_filename") {
      image_file = value;
    } else if (key == "weights_file") {
      // GPD's weight files are Caffe/raw folders; Dome's need converting
      // (dome import), so only a native file is taken.
      if (value.size() > 5 && value.substr(value.size() - 5) == ".dome")
        c.classifier_weights = value;
      else
        warnings.push_back(
            kw + ": not a Dome weight file; convert it with the importer and pass --weights");
    } else if (kIgnored.count(key)) {
      // meaningful to GPD only
    } else {
      warnings.push_back(kw + ": unknown key, ignored");
    }
  }
  for (const std::string* f : {&hand_file, &image_file}) {
    if (f->empty() || *f == "0") continue;
    const std::string path = (!f->empty() && (*f)[0] == '/') ? *f : dir + "/" + *f;
    std::ifstream probe(path);
    if (!probe) {
      warnings.push_back(name + ": geometry file '" + *f +
                         "' not found, using the values given here");
      continue;
    }
    read_gpd_config(path, c, warnings);
  }
}

void read_gpd_config(const std::string& path, DetectorConfig& config,
                     std::vector<std::string>& warnings) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open config file '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  const size_t slash = path.find_last_of('/');
  parse_gpd_config(ss.str(), path, slash == std::string::npos ? "." : path.substr(0, slash), config,
                   warnings);
}

}  // namespace dome::detect
