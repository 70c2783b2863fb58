#include "dome/weights/import_common.hpp"

#include <fstream>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/models/orientations.hpp"

namespace dome::import {

std::string read_file(const std::string& path, uint64_t max_bytes) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw Error(path + ": cannot open");
  const std::streamoff size = f.tellg();
  if (size < 0) throw Error(path + ": cannot determine the file size (not a regular file?)");
  if (static_cast<uint64_t>(size) > max_bytes)
    throw Error(path + ": " + std::to_string(size) + " bytes is more than the " +
                std::to_string(max_bytes) + " bytes any importable file may have");
  std::string bytes(static_cast<size_t>(size), '\0');
  f.seekg(0);
  if (size > 0 && !f.read(&bytes[0], size)) throw Error(path + ": read failed");
  return bytes;
}

uint64_t checked_elements(const std::vector<int64_t>& dims, const std::string& where) {
  uint64_t n = 1;
  for (int64_t d : dims) {
    if (d <= 0) throw Error(where + ": bad dimension " + std::to_string(d));
    // Checked before multiplying so the product cannot overflow.
    if (static_cast<uint64_t>(d) > kMaxTensorElements ||
        n * static_cast<uint64_t>(d) > kMaxTensorElements)
      throw Error(where + ": shape claims more than " + std::to_string(kMaxTensorElements) +
                  " elements; no Dome model has a tensor that large");
    n *= static_cast<uint64_t>(d);
  }
  return n;
}

ChainBuilder::ChainBuilder(Shape input, std::string where)
    : input_(input), shape_(std::move(input)), where_(std::move(where)) {
  if (shape_.size() != 3) throw Error(where_ + ": the network input must be C x H x W");
  for (int d : shape_)
    if (d <= 0 || d > 4096) throw Error(where_ + ": bad network input " + shape_to_string(shape_));
}

std::string ChainBuilder::where(const std::string& name) const {
  return where_ + ": layer '" + name + "'";
}

void ChainBuilder::conv(const std::string& name, Tensor weight, Tensor bias, int stride, int pad) {
  const std::string at = where(name);
  if (shape_.size() != 3)
    throw Error(at + ": convolution of a flattened " + shape_to_string(shape_) + " input");
  const Shape ws = weight.shape();  // a copy: weight is moved below
  if (ws.size() != 4 || ws[2] != ws[3])
    throw Error(at + ": weight " + shape_to_string(ws) + " is not O x I x k x k (square kernel)");
  if (ws[1] != shape_[0])
    throw Error(at + ": weight " + shape_to_string(ws) + " takes " + std::to_string(ws[1]) +
                " channels, its input " + shape_to_string(shape_) + " has " +
                std::to_string(shape_[0]));
  if (stride <= 0 || stride > 64 || pad < 0 || pad > 64)
    throw Error(at + ": stride " + std::to_string(stride) + " / pad " + std::to_string(pad) +
                " out of range");
  const int k = ws[2];
  if (shape_[1] + 2 * pad < k || shape_[2] + 2 * pad < k)
    throw Error(at + ": kernel " + std::to_string(k) + " larger than the input " +
                shape_to_string(shape_));
  if (bias.empty()) {
    bias = Tensor({ws[0]});
    bias.fill(0.f);
  }
  if (bias.shape() != Shape{ws[0]})
    throw Error(at + ": bias " + shape_to_string(bias.shape()) + " does not match " +
                std::to_string(ws[0]) + " filters");
  SourceLayer l;
  l.type = LayerType::Conv;
  l.source_name = name;
  l.in = ws[1];
  l.out = ws[0];
  l.kernel = k;
  l.stride = stride;
  l.pad = pad;
  l.weight = std::move(weight);
  l.bias = std::move(bias);
  shape_ = {ws[0], (shape_[1] + 2 * pad - k) / stride + 1, (shape_[2] + 2 * pad - k) / stride + 1};
  layers_.push_back(std::move(l));
}

void ChainBuilder::maxpool(const std::string& name, int kernel, int stride, bool ceil_rounding) {
  const std::string at = where(name);
  if (shape_.size() != 3)
    throw Error(at + ": pooling of a flattened " + shape_to_string(shape_) + " input");
  if (kernel <= 0 || kernel > 64 || stride <= 0 || stride > 64)
    throw Error(at + ": kernel " + std::to_string(kernel) + " / stride " + std::to_string(stride) +
                " out of range");
  if (shape_[1] < kernel || shape_[2] < kernel)
    throw Error(at + ": kernel " + std::to_string(kernel) + " larger than the input " +
                shape_to_string(shape_));
  Shape out = {shape_[0], (shape_[1] - kernel) / stride + 1, (shape_[2] - kernel) / stride + 1};
  if (ceil_rounding)
    for (int d : {1, 2})
      if ((shape_[d] - kernel) % stride != 0)
        throw Error(at + ": rounds its output size up (ceil), which for input " +
                    shape_to_string(shape_) + " differs from Dome's pooling (floor)");
  SourceLayer l;
  l.type = LayerType::MaxPool;
  l.source_name = name;
  l.kernel = kernel;
  l.stride = stride;
  shape_ = out;
  layers_.push_back(std::move(l));
}

void ChainBuilder::fc(const std::string& name, Tensor weight, Tensor bias) {
  const std::string at = where(name);
  const Shape ws = weight.shape();  // a copy: weight is moved below
  const size_t flat = shape_elements(shape_);
  if (ws.size() != 2 || static_cast<size_t>(ws[1]) != flat)
    throw Error(at + ": weight " + shape_to_string(ws) + " does not take the " +
                std::to_string(flat) + " inputs of " + shape_to_string(shape_));
  if (bias.empty()) {
    bias = Tensor({ws[0]});
    bias.fill(0.f);
  }
  if (bias.shape() != Shape{ws[0]})
    throw Error(at + ": bias " + shape_to_string(bias.shape()) + " does not match " +
                std::to_string(ws[0]) + " outputs");
  SourceLayer l;
  l.type = LayerType::FullyConnected;
  l.source_name = name;
  l.in = ws[1];
  l.out = ws[0];
  l.weight = std::move(weight);
  l.bias = std::move(bias);
  shape_ = {ws[0]};
  layers_.push_back(std::move(l));
}

void ChainBuilder::flatten(const std::string& /*name*/) {
  shape_ = {static_cast<int>(shape_elements(shape_))};
}

void ChainBuilder::activation(LayerType type, const std::string& name) {
  SourceLayer l;
  l.type = type;
  l.source_name = name;
  layers_.push_back(std::move(l));
}

namespace {

std::string describe_layer(const LayerDesc& l) {
  std::string s = layer_type_name(l.type);
  if (l.type == LayerType::Conv)
    s += " " + std::to_string(l.in) + "->" + std::to_string(l.out) + " k" +
         std::to_string(l.kernel) + " s" + std::to_string(l.stride) + " p" + std::to_string(l.pad);
  if (l.type == LayerType::MaxPool)
    s += " k" + std::to_string(l.kernel) + " s" + std::to_string(l.stride) + " p" +
         std::to_string(l.pad);
  if (l.type == LayerType::FullyConnected)
    s += " " + std::to_string(l.in) + "->" + std::to_string(l.out);
  return s;
}

LayerDesc to_desc(const SourceLayer& s) {
  LayerDesc l;
  l.type = s.type;
  l.name = s.source_name;
  l.in = s.in;
  l.out = s.out;
  l.kernel = s.kernel;
  l.stride = s.stride;
  l.pad = s.pad;
  // Only what the layer type uses takes part in comparisons with Dome's models.
  if (s.type != LayerType::Conv && s.type != LayerType::MaxPool) {
    l.kernel = 0;
    l.stride = 1;
    l.pad = 0;
  }
  if (s.type != LayerType::Conv && s.type != LayerType::FullyConnected) l.in = l.out = 0;
  return l;
}

// Same computation, whatever the layers are called.
bool same_structure(const LayerDesc& a, const LayerDesc& b) {
  LayerDesc x = a;
  x.name = b.name;
  return x == b;
}

// Index of the first layer where `have` departs from `want`, or -1.
int first_difference(const std::vector<LayerDesc>& have, const ModelDesc& want) {
  const size_t n = std::max(have.size(), want.layers.size());
  for (size_t i = 0; i < n; ++i)
    if (i >= have.size() || i >= want.layers.size() || !same_structure(have[i], want.layers[i]))
      return static_cast<int>(i);
  return -1;
}

}  // namespace

std::string describe(const std::vector<SourceLayer>& layers) {
  std::string s;
  for (const auto& l : layers) s += (s.empty() ? "" : ", ") + describe_layer(to_desc(l));
  return s;
}

WeightFile assemble(std::vector<SourceLayer> layers, const Shape& input,
                    const ImportOptions& options, nlohmann::json source, const std::string& where) {
  // Dome's classifiers end in logits; a source net that ends in a softmax over
  // two classes computes the same ranking and `dome classify` prints the
  // softmax anyway, so the layer is dropped and recorded, not hidden.
  if (layers.size() >= 2 && layers.back().type == LayerType::Softmax &&
      layers[layers.size() - 2].type == LayerType::FullyConnected &&
      layers[layers.size() - 2].out == 2) {
    source["dropped_layers"].push_back(
        {{"name", layers.back().source_name},
         {"type", "softmax"},
         {"why", "Dome's classifiers output the two logits; dome classify reports their softmax"}});
    layers.pop_back();
  }
  std::vector<LayerDesc> have;
  for (const auto& l : layers) have.push_back(to_desc(l));

  ModelDesc target;
  if (!options.model.empty()) {
    target = models::by_name(options.model);
  } else {
    bool found = false;
    for (const auto& name : models::builtin_model_names()) {
      ModelDesc m = models::by_name(name);
      if (m.input == input && first_difference(have, m) < 0) {
        target = m;
        found = true;
        break;
      }
    }
    if (!found) {
      std::string known;
      for (const auto& n : models::builtin_model_names()) known += (known.empty() ? "" : ", ") + n;
      throw Error(where + ": the network (input " + shape_to_string(input) + ": " +
                  describe(layers) + ") is none of Dome's models (" + known + ")");
    }
  }
  if (target.input != input)
    throw Error(where + ": the network's input is " + shape_to_string(input) + ", model '" +
                target.name + "' takes " + shape_to_string(target.input));
  const int diff = first_difference(have, target);
  if (diff >= 0) {
    const size_t i = static_cast<size_t>(diff);
    const std::string got =
        i < have.size() ? "'" + layers[i].source_name + "' (" + describe_layer(have[i]) + ")"
                        : "the end of the network";
    const std::string want =
        i < target.layers.size() ? describe_layer(target.layers[i]) : "the end of the network";
    throw Error(where + ": layer " + std::to_string(i + 1) + " is " + got + " where model '" +
                target.name + "' has " + want + "; the network is: " + describe(layers));
  }

  WeightFile w;
  w.model = target;
  for (size_t i = 0; i < layers.size(); ++i) {
    if (!target.layers[i].has_weights()) continue;
    w.tensors[target.layers[i].name + ".weight"] = std::move(layers[i].weight);
    w.tensors[target.layers[i].name + ".bias"] = std::move(layers[i].bias);
  }
  if (models::is_proposal_model(target)) {
    if (!options.dome_orientations)
      throw Error(where + ": model '" + target.name +
                  "' needs the orientation table its outputs refer to, and this file cannot carry "
                  "one; pass --orientations dome if the weights were trained for Dome's "
                  "quarter-dome table (models/orientations.hpp)");
    Tensor table({models::kDomeOrientations, 3, 3});
    const auto flat = models::quarter_dome_table_flat();
    std::copy(flat.begin(), flat.end(), table.data());
    w.tensors.emplace(kOrientationTensor, std::move(table));
    source["orientation_table"] = "Dome's quarter-dome table, as stated with --orientations dome";
  }
  w.metadata = {{"trained", options.trained}, {"source", std::move(source)}};
  w.validate(where);
  return w;
}

}  // namespace dome::import
