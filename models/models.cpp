#include "dome/models/models.hpp"

#include "dome/engine/error.hpp"

namespace dome::models {

namespace {

LayerDesc conv(const std::string& name, int in, int out) {
  LayerDesc l;
  l.type = LayerType::Conv;
  l.name = name;
  l.in = in;
  l.out = out;
  l.kernel = 5;
  return l;
}

LayerDesc pool(const std::string& name) {
  LayerDesc l;
  l.type = LayerType::MaxPool;
  l.name = name;
  l.kernel = 2;
  l.stride = 2;
  return l;
}

LayerDesc fc(const std::string& name, int in, int out) {
  LayerDesc l;
  l.type = LayerType::FullyConnected;
  l.name = name;
  l.in = in;
  l.out = out;
  return l;
}

LayerDesc simple(LayerType type, const std::string& name) {
  LayerDesc l;
  l.type = type;
  l.name = name;
  return l;
}

// The shared LeNet trunk: two 5x5 convolutions with 2x2 pooling, fc1 + ReLU.
ModelDesc trunk(const std::string& name, int channels, bool relu_after_conv) {
  ModelDesc m;
  m.name = name;
  m.input = {channels, kImageSize, kImageSize};
  m.layers.push_back(conv("conv1", channels, 20));
  if (relu_after_conv) m.layers.push_back(simple(LayerType::ReLU, "relu_conv1"));
  m.layers.push_back(pool("pool1"));
  m.layers.push_back(conv("conv2", 20, 50));
  if (relu_after_conv) m.layers.push_back(simple(LayerType::ReLU, "relu_conv2"));
  m.layers.push_back(pool("pool2"));
  m.layers.push_back(fc("fc1", 50 * 12 * 12, 500));
  m.layers.push_back(simple(LayerType::ReLU, "relu_fc1"));
  return m;
}

}  // namespace

ModelDesc lenet(int channels, bool relu_after_conv) {
  if (channels != 15 && channels != 12 && channels != 3 && channels != 4)
    throw Error("lenet: channels must be 15, 12, 3 or 4, not " + std::to_string(channels));
  ModelDesc m = trunk("lenet-" + std::to_string(channels) + (relu_after_conv ? "-relu" : ""),
                      channels, relu_after_conv);
  m.layers.push_back(fc("fc2", 500, 2));
  return m;
}

ModelDesc psn196(bool relu_after_conv) {
  ModelDesc m = trunk(relu_after_conv ? "psn-196-relu" : "psn-196", 3, relu_after_conv);
  m.layers.push_back(fc("fc2", 500, kProposalOutputs));
  m.layers.push_back(simple(LayerType::Sigmoid, "sigmoid"));
  return m;
}

std::vector<std::string> builtin_model_names() {
  return {"lenet-15",     "lenet-15-relu", "lenet-12",     "lenet-12-relu", "lenet-3",
          "lenet-3-relu", "lenet-4",       "lenet-4-relu", "psn-196",       "psn-196-relu"};
}

ModelDesc by_name(const std::string& name) {
  for (int c : {15, 12, 3, 4}) {
    const std::string base = "lenet-" + std::to_string(c);
    if (name == base) return lenet(c, false);
    if (name == base + "-relu") return lenet(c, true);
  }
  if (name == "psn-196") return psn196(false);
  if (name == "psn-196-relu") return psn196(true);
  std::string known;
  for (const auto& n : builtin_model_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown model '" + name + "' (known: " + known + ")");
}

bool is_proposal_model(const ModelDesc& model) { return model.name.rfind("psn-", 0) == 0; }

}  // namespace dome::models
