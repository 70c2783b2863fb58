// The grasp networks Dome runs, as layer lists (SPEC section 5).
//
//   lenet-C       conv(C->20) pool conv(20->50) pool fc(7200->500) relu fc(500->2)
//                 (GPD's Caffe-trained variant: no ReLU after the convolutions)
//   lenet-C-relu  the same with ReLU after each convolution, before pooling
//                 (GPD's PyTorch-trained variant)
//   psn-196       conv(3->20) pool conv(20->50) pool fc(7200->500) relu fc(500->196) sigmoid
//   psn-196-relu  the same with ReLU after each convolution
//
// C is 15, 12, 3 or 4. The classifiers output two logits; GPD's score is
// logit[1] - logit[0]. The proposal net outputs 196 probabilities, one per
// orientation of models/orientations.hpp.
#pragma once

#include <string>
#include <vector>

#include "dome/engine/model_desc.hpp"

namespace dome::models {

constexpr int kImageSize = 60;
constexpr int kProposalOutputs = 196;

ModelDesc lenet(int channels, bool relu_after_conv);
ModelDesc psn196(bool relu_after_conv);

// Any name listed by builtin_model_names(); throws dome::Error otherwise.
ModelDesc by_name(const std::string& name);
std::vector<std::string> builtin_model_names();

// True for the proposal-net family, whose weight files must carry the
// orientation table.
bool is_proposal_model(const ModelDesc& model);

}  // namespace dome::models
