// How `dome detect` and `dome demo` pick their networks from the command
// line: an explicit weight file, a shipped model by name, or the antipodal
// test; by default Dome's shipped weights (weights/shipped.hpp) for the
// pipeline: lenet-15-relu for gpd, psn-196-relu proposals + lenet-4-relu
// for qd. A weights_file from a GPD .cfg counts as explicit.
#pragma once

#include <string>

#include "dome/detect/config.hpp"

namespace dome::cli {

struct NetworkOptions {
  std::string weights;           // --weights FILE
  std::string classifier;        // --classifier antipodal|lenet-15|...
  std::string proposal_weights;  // --proposal-weights FILE
  std::string proposals;         // --proposals antipodal|psn-196
  std::string gripper;           // --gripper NAME (train/grippers.hpp)
};

// The options' lines for a usage text (a macro so that it joins the literal).
#define DOME_NETWORK_USAGE                                                                        \
  "  --classifier NAME       antipodal (the geometric test) or a shipped network: lenet-15,\n"    \
  "                          lenet-12, lenet-3 (gpd), lenet-4 (qd); default lenet-15 / lenet-4\n" \
  "  --weights FILE          any Dome native classifier file instead of a shipped one\n"          \
  "  --proposals NAME        qd proposals: psn-196 (shipped, default) or antipodal\n"             \
  "  --proposal-weights FILE any psn-196 native file instead of the shipped one\n"                \
  "  --gripper NAME          hand and image geometry: gpd-default or robotiq-2f85 (default:\n"    \
  "                          the classifier file's recorded geometry, else the .cfg / GPD's)\n"

// Sets cfg.classifier_weights and cfg.proposal_weights (empty = antipodal);
// cfg.pipeline must already be set. A classifier trained for a hand records
// its hand and image geometry: it is adopted when the user set none (no
// --gripper, GPD's default hand in the .cfg), and a different explicit
// geometry is an error rather than silently wrong images. Throws
// dome::Error on contradictions, unknown names and missing shipped files.
void choose_networks(const NetworkOptions& o, detect::DetectorConfig& cfg);

}  // namespace dome::cli
