#include "dome/engine/model_desc.hpp"

#include <sstream>

#include "dome/engine/error.hpp"

namespace dome {

namespace {
struct TypeName {
  LayerType type;
  const char* name;
};
constexpr TypeName kTypeNames[] = {
    {LayerType::Conv, "conv"}, {LayerType::MaxPool, "maxpool"}, {LayerType::FullyConnected, "fc"},
    {LayerType::ReLU, "relu"}, {LayerType::Softmax, "softmax"}, {LayerType::Sigmoid, "sigmoid"},
};

// Limits that keep a hostile file from asking for absurd allocations.
constexpr int kMaxDim = 1 << 16;
constexpr int kMaxLayers = 256;
}  // namespace

const char* layer_type_name(LayerType type) {
  for (const auto& t : kTypeNames)
    if (t.type == type) return t.name;
  return "?";
}

LayerType layer_type_from_name(const std::string& name) {
  for (const auto& t : kTypeNames)
    if (name == t.name) return t.type;
  throw Error("unknown layer type '" + name +
              "' (known: conv, maxpool, fc, relu, softmax, sigmoid)");
}

bool LayerDesc::operator==(const LayerDesc& o) const {
  return type == o.type && name == o.name && in == o.in && out == o.out && kernel == o.kernel &&
         stride == o.stride && pad == o.pad;
}

std::vector<Shape> ModelDesc::layer_output_shapes() const {
  if (input.size() != 3) throw Error("model '" + name + "': input must be {C, H, W}");
  for (int d : input)
    if (d <= 0 || d > kMaxDim)
      throw Error("model '" + name + "': bad input " + shape_to_string(input));
  if (layers.size() > static_cast<size_t>(kMaxLayers))
    throw Error("model '" + name + "': too many layers");
  std::vector<Shape> shapes;
  Shape cur = input;
  for (const LayerDesc& l : layers) {
    const std::string where =
        "model '" + name + "', layer '" + l.name + "' (" + layer_type_name(l.type) + ")";
    switch (l.type) {
      case LayerType::Conv: {
        if (cur.size() != 3)
          throw Error(where + ": needs a C x H x W input, got " + shape_to_string(cur));
        if (l.in != cur[0])
          throw Error(where + ": expects " + std::to_string(l.in) + " input channels, gets " +
                      shape_to_string(cur));
        if (l.out <= 0 || l.out > kMaxDim || l.kernel <= 0 || l.kernel > 64 || l.stride <= 0 ||
            l.stride > 64 || l.pad < 0 || l.pad > 64)
          throw Error(where + ": bad parameters");
        int oh = (cur[1] + 2 * l.pad - l.kernel) / l.stride + 1;
        int ow = (cur[2] + 2 * l.pad - l.kernel) / l.stride + 1;
        if (cur[1] + 2 * l.pad < l.kernel || cur[2] + 2 * l.pad < l.kernel)
          throw Error(where + ": kernel larger than input " + shape_to_string(cur));
        cur = {l.out, oh, ow};
        break;
      }
      case LayerType::MaxPool: {
        if (cur.size() != 3)
          throw Error(where + ": needs a C x H x W input, got " + shape_to_string(cur));
        if (l.kernel <= 0 || l.kernel > 64 || l.stride <= 0 || l.stride > 64 || l.pad != 0)
          throw Error(where + ": bad parameters (pad must be 0)");
        if (cur[1] < l.kernel || cur[2] < l.kernel)
          throw Error(where + ": kernel larger than input " + shape_to_string(cur));
        cur = {cur[0], (cur[1] - l.kernel) / l.stride + 1, (cur[2] - l.kernel) / l.stride + 1};
        break;
      }
      case LayerType::FullyConnected: {
        const size_t flat = shape_elements(cur);
        if (static_cast<size_t>(l.in) != flat)
          throw Error(where + ": expects " + std::to_string(l.in) + " inputs, gets " +
                      shape_to_string(cur) + " = " + std::to_string(flat));
        if (l.out <= 0 || l.out > kMaxDim) throw Error(where + ": bad output size");
        cur = {l.out};
        break;
      }
      case LayerType::ReLU:
      case LayerType::Softmax:
      case LayerType::Sigmoid:
        break;
    }
    shapes.push_back(cur);
  }
  return shapes;
}

Shape ModelDesc::output_shape() const {
  auto shapes = layer_output_shapes();
  return shapes.empty() ? input : shapes.back();
}

int ModelDesc::output_size() const { return static_cast<int>(shape_elements(output_shape())); }

std::vector<ModelDesc::TensorSpec> ModelDesc::tensor_specs() const {
  std::vector<TensorSpec> specs;
  for (const LayerDesc& l : layers) {
    if (l.type == LayerType::Conv) {
      specs.push_back({l.name + ".weight", {l.out, l.in, l.kernel, l.kernel}});
      specs.push_back({l.name + ".bias", {l.out}});
    } else if (l.type == LayerType::FullyConnected) {
      specs.push_back({l.name + ".weight", {l.out, l.in}});
      specs.push_back({l.name + ".bias", {l.out}});
    }
  }
  return specs;
}

double ModelDesc::macs_per_image() const {
  auto shapes = layer_output_shapes();
  double macs = 0;
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerDesc& l = layers[i];
    if (l.type == LayerType::Conv)
      macs += double(shape_elements(shapes[i])) * l.in * l.kernel * l.kernel;
    else if (l.type == LayerType::FullyConnected)
      macs += double(l.in) * l.out;
  }
  return macs;
}

nlohmann::json ModelDesc::to_json() const {
  nlohmann::json j;
  j["name"] = name;
  j["input"] = input;
  j["layers"] = nlohmann::json::array();
  for (const LayerDesc& l : layers) {
    nlohmann::json jl = {{"type", layer_type_name(l.type)}, {"name", l.name}};
    if (l.has_weights()) {
      jl["in"] = l.in;
      jl["out"] = l.out;
    }
    if (l.type == LayerType::Conv || l.type == LayerType::MaxPool) {
      jl["kernel"] = l.kernel;
      jl["stride"] = l.stride;
      jl["pad"] = l.pad;
    }
    j["layers"].push_back(jl);
  }
  return j;
}

ModelDesc ModelDesc::from_json(const nlohmann::json& j) {
  ModelDesc m;
  try {
    m.name = j.at("name").get<std::string>();
    m.input = j.at("input").get<Shape>();
    const auto& layers = j.at("layers");
    if (!layers.is_array() || layers.size() > static_cast<size_t>(kMaxLayers))
      throw Error("model: 'layers' must be an array of at most 256 layers");
    for (const auto& jl : layers) {
      LayerDesc l;
      l.type = layer_type_from_name(jl.at("type").get<std::string>());
      l.name = jl.at("name").get<std::string>();
      if (l.has_weights()) {
        l.in = jl.at("in").get<int>();
        l.out = jl.at("out").get<int>();
      }
      if (l.type == LayerType::Conv || l.type == LayerType::MaxPool) {
        l.kernel = jl.at("kernel").get<int>();
        l.stride = jl.at("stride").get<int>();
        l.pad = jl.at("pad").get<int>();
      }
      m.layers.push_back(l);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("model description: ") + e.what());
  }
  m.layer_output_shapes();  // validates
  for (size_t a = 0; a < m.layers.size(); ++a)
    for (size_t b = a + 1; b < m.layers.size(); ++b)
      if (m.layers[a].has_weights() && m.layers[b].has_weights() &&
          m.layers[a].name == m.layers[b].name)
        throw Error("model description: duplicate layer name '" + m.layers[a].name + "'");
  return m;
}

std::string ModelDesc::summary() const {
  std::ostringstream os;
  auto shapes = layer_output_shapes();
  os << name << ": input " << shape_to_string(input) << "\n";
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerDesc& l = layers[i];
    os << "  " << layer_type_name(l.type) << " " << l.name;
    if (l.type == LayerType::Conv)
      os << " " << l.in << "->" << l.out << " k" << l.kernel << " s" << l.stride << " p" << l.pad;
    if (l.type == LayerType::MaxPool) os << " k" << l.kernel << " s" << l.stride;
    if (l.type == LayerType::FullyConnected) os << " " << l.in << "->" << l.out;
    os << " -> " << shape_to_string(shapes[i]) << "\n";
  }
  return os.str();
}

}  // namespace dome
