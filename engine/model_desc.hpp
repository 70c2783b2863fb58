// A network described as a layer list. This is what a weight file stores and
// what the runtime compiles; the networks in models/ are functions returning
// one of these, never hard-coded forward passes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dome/engine/tensor.hpp"

namespace dome {

enum class LayerType { Conv, MaxPool, FullyConnected, ReLU, Softmax, Sigmoid };

const char* layer_type_name(LayerType type);
LayerType layer_type_from_name(const std::string& name);

struct LayerDesc {
  LayerType type = LayerType::ReLU;
  std::string name;  // Tensor names are "<name>.weight" and "<name>.bias".
  // Conv: in/out channels; FullyConnected: in/out features.
  int in = 0;
  int out = 0;
  // Conv and MaxPool.
  int kernel = 0;
  int stride = 1;
  int pad = 0;

  bool has_weights() const { return type == LayerType::Conv || type == LayerType::FullyConnected; }
  bool operator==(const LayerDesc& o) const;
};

struct ModelDesc {
  std::string name;  // e.g. "lenet-15", "lenet-15-relu", "psn-196"
  Shape input;       // per image: {C, H, W}
  std::vector<LayerDesc> layers;

  // Shape of each layer's output for one image; throws dome::Error naming the
  // layer when the list is inconsistent (e.g. fc input != flattened size).
  std::vector<Shape> layer_output_shapes() const;
  Shape output_shape() const;
  int output_size() const;

  // The weight and bias tensors the model needs, in canonical layout:
  // conv OIHW, fully connected OI (input flattened channel-major, C*H*W).
  struct TensorSpec {
    std::string name;
    Shape shape;
  };
  std::vector<TensorSpec> tensor_specs() const;

  // Multiply-accumulates per image of every weighted layer.
  double macs_per_image() const;

  bool operator==(const ModelDesc& o) const { return input == o.input && layers == o.layers; }
  bool operator!=(const ModelDesc& o) const { return !(*this == o); }

  nlohmann::json to_json() const;
  static ModelDesc from_json(const nlohmann::json& j);  // validates
  std::string summary() const;  // one line per layer, for messages and `dome inspect`
};

}  // namespace dome
