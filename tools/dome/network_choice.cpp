#include "network_choice.hpp"

#include <cmath>

#include "dome/engine/error.hpp"
#include "dome/train/grippers.hpp"
#include "dome/weights/shipped.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {

namespace {

// "lenet-15" and "lenet-15-relu" both name the shipped lenet-15-relu.
std::string shipped(const std::string& name) {
  const bool has_suffix = name.size() > 5 && name.compare(name.size() - 5, 5, "-relu") == 0;
  return shipped_weights_file(has_suffix ? name : name + "-relu");
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-9; }

bool same_hand(const HandGeometry& a, const HandGeometry& b) {
  return same(a.finger_width, b.finger_width) &&
         same(a.hand_outer_diameter, b.hand_outer_diameter) && same(a.hand_depth, b.hand_depth) &&
         same(a.hand_height, b.hand_height) && same(a.init_bite, b.init_bite);
}

bool same_volume(const ImageGeometry& a, const ImageGeometry& b) {
  return same(a.volume_width, b.volume_width) && same(a.volume_depth, b.volume_depth) &&
         same(a.volume_height, b.volume_height);
}

std::string describe(const HandGeometry& h, const ImageGeometry& i) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "hand outer diameter %g, finger width %g, depth %g, height %g, init bite %g; image "
                "volume %g x %g x %g m",
                h.hand_outer_diameter, h.finger_width, h.hand_depth, h.hand_height, h.init_bite,
                i.volume_width, i.volume_depth, i.volume_height);
  return buf;
}

// The hand and image volume a classifier file was trained for, if recorded.
bool recorded_geometry(const std::string& path, HandGeometry& hand, ImageGeometry& image) {
  const nlohmann::json meta = read_weight_header(path).value("metadata", nlohmann::json::object());
  if (!meta.contains("hand_geometry") || !meta.contains("encoder")) return false;
  const auto& h = meta["hand_geometry"];
  const auto& e = meta["encoder"];
  try {
    hand.finger_width = h.at("finger_width").get<double>();
    hand.hand_outer_diameter = h.at("hand_outer_diameter").get<double>();
    hand.hand_depth = h.at("hand_depth").get<double>();
    hand.hand_height = h.at("hand_height").get<double>();
    hand.init_bite = h.at("init_bite").get<double>();
    image.volume_width = e.at("volume_width").get<double>();
    image.volume_depth = e.at("volume_depth").get<double>();
    image.volume_height = e.at("volume_height").get<double>();
  } catch (const nlohmann::json::exception& ex) {
    throw Error("weights '" + path + "': malformed hand_geometry / encoder metadata: " + ex.what());
  }
  return true;
}

void apply_geometry(const NetworkOptions& o, detect::DetectorConfig& cfg) {
  bool explicit_geometry = !same_hand(cfg.hand, HandGeometry{});  // a .cfg changed the hand
  if (!o.gripper.empty()) {
    const train::Gripper g = train::gripper_by_name(o.gripper);
    cfg.hand = g.hand;
    cfg.image.volume_width = g.image.volume_width;
    cfg.image.volume_depth = g.image.volume_depth;
    cfg.image.volume_height = g.image.volume_height;
    cfg.max_aperture = g.max_aperture;
    explicit_geometry = true;
  }
  if (cfg.classifier_weights.empty()) return;
  HandGeometry hand;
  ImageGeometry image;
  if (!recorded_geometry(cfg.classifier_weights, hand, image)) return;
  if (same_hand(hand, cfg.hand) && same_volume(image, cfg.image)) return;
  if (explicit_geometry)
    throw Error("classifier weights '" + cfg.classifier_weights + "' were trained for " +
                describe(hand, image) + ", but the configuration asks for " +
                describe(cfg.hand, cfg.image) +
                " (drop --gripper / the .cfg's hand keys to use the file's geometry)");
  cfg.hand = hand;
  cfg.image.volume_width = image.volume_width;
  cfg.image.volume_depth = image.volume_depth;
  cfg.image.volume_height = image.volume_height;
  cfg.max_aperture = std::min(cfg.max_aperture, hand.hand_outer_diameter - 2 * hand.finger_width);
}

}  // namespace

void choose_networks(const NetworkOptions& o, detect::DetectorConfig& cfg) {
  const bool qd = cfg.pipeline == detect::Pipeline::QuarterDome;
  if (!o.weights.empty() && !o.classifier.empty())
    throw Error("give either --weights FILE or --classifier NAME, not both");
  if (!o.weights.empty())
    cfg.classifier_weights = o.weights;
  else if (o.classifier == "antipodal")
    cfg.classifier_weights.clear();
  else if (!o.classifier.empty())
    cfg.classifier_weights = shipped(o.classifier);
  else if (cfg.classifier_weights.empty())  // nothing on the command line or in a .cfg
    cfg.classifier_weights = shipped(qd ? "lenet-4" : "lenet-15");

  if (!o.proposal_weights.empty() && !o.proposals.empty())
    throw Error("give either --proposal-weights FILE or --proposals NAME, not both");
  apply_geometry(o, cfg);
  if (!qd) {
    if (!o.proposal_weights.empty() || !o.proposals.empty())
      throw Error("--proposals / --proposal-weights apply to --pipeline qd only");
    cfg.proposal_weights.clear();
    return;
  }
  if (!o.proposal_weights.empty())
    cfg.proposal_weights = o.proposal_weights;
  else if (o.proposals == "antipodal")
    cfg.proposal_weights.clear();
  else
    cfg.proposal_weights = shipped(o.proposals.empty() ? "psn-196" : o.proposals);
}

}  // namespace dome::cli
