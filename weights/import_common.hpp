// Shared machinery of the offline importers (weights/import_*.cpp): bounded
// file reading, the framework-neutral layer list every importer produces, and
// the step that checks that list against a Dome model and builds the native
// WeightFile.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dome/engine/model_desc.hpp"
#include "dome/engine/tensor.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::import {

struct ImportOptions {
  // Dome model the weights are for ("" = infer from the source).
  std::string model;
  // Proposal nets need Dome's orientation table, which no source format can
  // carry: the user must state that the weights were trained for it.
  bool dome_orientations = false;
  // Recorded as metadata["trained"]; false for test and benchmark weights.
  bool trained = true;
};

// Bounds on what any source file may cost. The largest real tensor (fc1 of
// LeNet) is 3.6 M floats; nothing Dome can run needs more than these.
constexpr uint64_t kMaxSourceBytes = 512ull << 20;
constexpr uint64_t kMaxTensorElements = 64ull << 20;

// Whole file into memory; refuses files larger than `max_bytes`, naming the
// file.
std::string read_file(const std::string& path, uint64_t max_bytes = kMaxSourceBytes);

// Product of dims, refusing negative, zero or absurd ones before anything is
// allocated. `where` names the tensor in the error.
uint64_t checked_elements(const std::vector<int64_t>& dims, const std::string& where);

// One layer of a source network, in Dome's terms, with its tensors already in
// canonical layout (conv OIHW, fully connected OI with channel-major input).
struct SourceLayer {
  LayerType type = LayerType::ReLU;
  std::string source_name;  // the layer / node name in the source file
  int in = 0, out = 0, kernel = 0, stride = 1, pad = 0;
  Tensor weight, bias;  // only for Conv and FullyConnected
};

// Builds the layer chain of a source network while tracking the per-image
// shape, so every importer checks shapes the same way and names the source
// layer when something does not fit.
class ChainBuilder {
 public:
  ChainBuilder(Shape input, std::string where);
  // weight {O, I, k, k} (OIHW); bias {O} or empty for none.
  void conv(const std::string& name, Tensor weight, Tensor bias, int stride, int pad);
  // ceil_rounding: the source rounds the output size up (Caffe, OpenVINO
  // "ceil"); accepted only where that gives the same size as Dome's floor.
  void maxpool(const std::string& name, int kernel, int stride, bool ceil_rounding);
  // weight {O, I} with I the channel-major flattened input; bias {O} or empty.
  void fc(const std::string& name, Tensor weight, Tensor bias);
  // Flattening to C*H*W channel-major: what Dome's fc does implicitly.
  void flatten(const std::string& name);
  void activation(LayerType type, const std::string& name);

  const Shape& shape() const { return shape_; }
  const Shape& input() const { return input_; }
  std::vector<SourceLayer>& layers() { return layers_; }
  std::string where(const std::string& name) const;

 private:
  Shape input_, shape_;
  std::string where_;
  std::vector<SourceLayer> layers_;
};

// Checks the layers against `options.model` (or, when empty, against every
// built-in model) and returns the WeightFile with Dome's tensor names.
// A trailing Softmax over the two logits of a classifier is dropped and
// recorded in the source record: Dome's classifiers output logits, and
// `dome classify` reports both the logit difference and the softmax.
// `source` becomes metadata["source"]; options.trained metadata["trained"].
WeightFile assemble(std::vector<SourceLayer> layers, const Shape& input,
                    const ImportOptions& options, nlohmann::json source, const std::string& where);

// "conv 15->20 k5 s1 p0, maxpool k2 s2, ..." for error messages.
std::string describe(const std::vector<SourceLayer>& layers);

}  // namespace dome::import
