// The quarter-dome proposal net (PSN-196) applied to the samples of one cloud.
//
// Two ways to get the same scores:
//  * PerCrop (the reference): crop the three height-map windows of every
//    sample (encoders/proposal_maps.hpp) and run the whole network on them.
//  * SharedConv1 (the default): conv1 is linear in its three input channels
//    and channel v of every crop is a window of the same whole height map v.
//    So conv1 is run once per cloud on each whole (padded) map, one response
//    plane per (view, output channel) with no bias; a sample's conv1 output is
//    then the sum of its three windows of those planes plus the bias, followed
//    by the model's ReLU / 2x2 max pool (applied to the sum: max commutes with
//    adding a constant and with ReLU). The rest of the network (conv2 on) runs
//    on those. Exact up to float summation order (three per-view chains added
//    instead of one chain over all taps); tests/detect/proposal_net_test.cpp
//    compares the two. For 500 samples conv1 costs 3 x 20 planes of 216^2
//    instead of 500 x 20 of 56^2 (about 30x less).
// Models whose first layers are not conv (stride 1, no padding) [ReLU]
// [2x2/2 max pool] use PerCrop.
//
// score() is const and thread safe: each call borrows networks and buffers
// from internal pools (kept alive across calls, so a repeated call allocates
// nothing), and its results do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "dome/detect/timings.hpp"
#include "dome/encoders/proposal_maps.hpp"
#include "dome/engine/model_desc.hpp"
#include "dome/engine/thread_pool.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::detect {

class ProposalNet {
 public:
  enum class Mode { SharedConv1, PerCrop };

  // threads: the networks' thread count (<= 0: all hardware threads); bf16:
  // NetworkOptions::bf16 for the networks (the whole-map conv1 stays fp32).
  ProposalNet(const WeightFile& weights, int threads, bool bf16 = false);
  ~ProposalNet();

  const ModelDesc& model() const;
  Shape input_shape() const;  // per crop {3, c, c}
  int outputs() const;
  bool supports_shared_conv1() const;

  // Scores every sample (camera-frame points of `maps`' cloud): out becomes
  // samples.size() x outputs(), row-major. Samples outside the maps' cube get
  // a zero crop in PerCrop mode; their flag is set in the returned stats and
  // their scores are whatever the network gives (the caller discards them).
  // Stage times go to `timings` ("conv1_maps", "crop", "proposal").
  // SharedConv1 falls back to PerCrop when the model does not support it.
  CropStats score(const ThreeViewMaps& maps, const std::vector<Eigen::Vector3d>& samples,
                  std::vector<float>& out, ThreadPool& pool, Timings& timings,
                  const ProgressFn& progress = {}, Mode mode = Mode::SharedConv1) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace dome::detect
