#include "dome/weights/import_openvino.hpp"

#include <tinyxml2.h>

#include <cstring>
#include <map>
#include <set>

#include "dome/engine/error.hpp"

namespace dome::import {

namespace {

using tinyxml2::XMLElement;

// Whole non-negative decimal number, bounded; anything else is an error.
uint64_t parse_u64(const char* s, uint64_t max, const std::string& what) {
  if (!s || !*s) throw Error(what + ": missing");
  uint64_t v = 0;
  for (const char* p = s; *p; ++p) {
    if (*p < '0' || *p > '9') throw Error(what + ": '" + s + "' is not a non-negative integer");
    v = v * 10 + static_cast<uint64_t>(*p - '0');
    if (v > max)
      throw Error(what + ": " + s + " is out of range (at most " + std::to_string(max) + ")");
  }
  return v;
}

// Comma-separated integers ("5,5", "1,7200", "-1,7200").
std::vector<int64_t> parse_list(const std::string& s, const std::string& what) {
  std::vector<int64_t> v;
  size_t i = 0;
  while (i <= s.size()) {
    const size_t j = std::min(s.find(',', i), s.size());
    std::string item = s.substr(i, j - i);
    bool neg = !item.empty() && item[0] == '-';
    if (neg) item = item.substr(1);
    if (v.size() >= 8) throw Error(what + ": too many values in '" + s + "'");
    const int64_t x = static_cast<int64_t>(parse_u64(item.c_str(), 1u << 30, what));
    v.push_back(neg ? -x : x);
    i = j + 1;
  }
  return v;
}

// A layer's <data> attributes, each read at most once; finish() refuses the
// ones no code asked for, so nothing unsupported is silently skipped.
class Attributes {
 public:
  Attributes(const XMLElement* data, std::string where) : where_(std::move(where)) {
    if (!data) return;
    for (const auto* a = data->FirstAttribute(); a; a = a->Next()) map_[a->Name()] = a->Value();
  }
  bool has(const std::string& k) const { return map_.count(k) != 0; }
  std::string str(const std::string& k, const std::string& fallback) {
    used_.insert(k);
    auto it = map_.find(k);
    return it == map_.end() ? fallback : it->second;
  }
  int64_t integer(const std::string& k, int64_t fallback) {
    const std::string s = str(k, "");
    if (s.empty()) return fallback;
    const auto v = parse_list(s, where_ + ": attribute " + k);
    if (v.size() != 1) throw Error(where_ + ": attribute " + k + " must be one integer");
    return v[0];
  }
  // A square 2-D value from "k" ("5,5") or from "k-x"/"k-y" (IR v2 names).
  int square(const std::string& list_name, const std::string& xy_name, int fallback) {
    std::vector<int64_t> v;
    if (has(list_name)) v = parse_list(str(list_name, ""), where_ + ": attribute " + list_name);
    if (has(xy_name + "-x") || has(xy_name + "-y")) {
      const std::vector<int64_t> xy = {integer(xy_name + "-x", fallback),
                                       integer(xy_name + "-y", fallback)};
      if (!v.empty() && v != xy)
        throw Error(where_ + ": " + list_name + " and " + xy_name + "-x/-y disagree");
      v = xy;
    }
    if (v.empty()) return fallback;
    for (int64_t x : v)
      if (x != v[0] || x < 0 || x > 64)
        throw Error(where_ + ": " + list_name + " must be equal values in 0..64 (square), got " +
                    str(list_name, xy_name + "-x/-y"));
    return static_cast<int>(v[0]);
  }
  void finish() {
    for (const auto& [k, v] : map_)
      if (!used_.count(k))
        throw Error(where_ + ": attribute " + k + "=\"" + v + "\" is not supported");
  }

 private:
  std::string where_;
  std::map<std::string, std::string> map_;
  std::set<std::string> used_;
};

struct Layer {
  int id = 0;
  std::string name, type;
  const XMLElement* element = nullptr;
  std::map<int, Shape> in_ports, out_ports;  // dims per port id
};

std::map<int, Shape> ports(const XMLElement* parent, const std::string& where) {
  std::map<int, Shape> out;
  if (!parent) return out;
  for (const XMLElement* p = parent->FirstChildElement("port"); p;
       p = p->NextSiblingElement("port")) {
    const int id = static_cast<int>(parse_u64(p->Attribute("id"), 1u << 20, where + ": port id"));
    Shape dims;
    for (const XMLElement* d = p->FirstChildElement("dim"); d; d = d->NextSiblingElement("dim")) {
      if (dims.size() >= 8)
        throw Error(where + ": port " + std::to_string(id) + " has too many dims");
      dims.push_back(static_cast<int>(parse_u64(d->GetText(), 1u << 30, where + ": dim")));
    }
    if (!out.emplace(id, dims).second)
      throw Error(where + ": two ports with id " + std::to_string(id));
  }
  return out;
}

// The per-image part of an N x ... port shape.
Shape per_image(const Shape& dims) {
  return dims.size() > 1 ? Shape(dims.begin() + 1, dims.end()) : Shape{};
}

class Blobs {
 public:
  Blobs(const std::string& bin, std::string where) : bin_(bin), where_(std::move(where)) {}
  // FP32 values of blob `name` of layer `l`, which must hold shape `want`.
  Tensor read(const Layer& l, const std::string& name, const Shape& want,
              const std::string& at) const {
    const XMLElement* blobs = l.element->FirstChildElement("blobs");
    const XMLElement* b = blobs ? blobs->FirstChildElement(name.c_str()) : nullptr;
    if (!b)
      b = l.element->FirstChildElement(name.c_str());  // older IRs put them directly in <layer>
    if (!b) throw Error(at + ": has no <" + name + "> blob");
    const uint64_t offset =
        parse_u64(b->Attribute("offset"), kMaxSourceBytes, at + ": " + name + " offset");
    const uint64_t size =
        parse_u64(b->Attribute("size"), kMaxSourceBytes, at + ": " + name + " size");
    const uint64_t n =
        checked_elements(std::vector<int64_t>(want.begin(), want.end()), at + ": " + name);
    if (size != n * 4)
      throw Error(at + ": " + name + " blob has " + std::to_string(size) + " bytes, shape " +
                  shape_to_string(want) + " in FP32 needs " + std::to_string(n * 4));
    if (offset > bin_.size() || size > bin_.size() - offset)
      throw Error(at + ": " + name + " blob [" + std::to_string(offset) + ", +" +
                  std::to_string(size) + ") lies beyond the end of the .bin (" +
                  std::to_string(bin_.size()) + " bytes)");
    Tensor t(want);
    std::memcpy(t.data(), bin_.data() + offset, size);
    return t;
  }
  // Every blob element of a layer must be one Dome reads.
  static void check_names(const Layer& l, const std::string& at) {
    const XMLElement* blobs = l.element->FirstChildElement("blobs");
    for (const XMLElement* b = blobs ? blobs->FirstChildElement() : nullptr; b;
         b = b->NextSiblingElement())
      if (std::strcmp(b->Name(), "weights") != 0 && std::strcmp(b->Name(), "biases") != 0)
        throw Error(at + ": blob <" + std::string(b->Name()) + "> is not supported");
  }

 private:
  const std::string& bin_;
  std::string where_;
};

}  // namespace

WeightFile import_openvino(const std::string& xml, const std::string& bin,
                           const ImportOptions& options) {
  return import_openvino_bytes(read_file(xml, 16u << 20), read_file(bin), options, xml,
                               {{"kind", "openvino"}, {"paths", {xml, bin}}});
}

WeightFile import_openvino_bytes(const std::string& xml_text, const std::string& bin_bytes,
                                 const ImportOptions& options, const std::string& where,
                                 nlohmann::json source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml_text.data(), xml_text.size()) != tinyxml2::XML_SUCCESS)
    throw Error(where +
                ": not well-formed XML: " + (doc.ErrorStr() ? doc.ErrorStr() : "parse failed"));
  const XMLElement* net = doc.FirstChildElement("net");
  if (!net) throw Error(where + ": no <net> element; not an OpenVINO IR file");
  const uint64_t version = parse_u64(net->Attribute("version"), 1000, where + ": <net> version");
  if (version < 2 || version > 7)
    throw Error(
        where + ": IR version " + std::to_string(version) +
        " is not supported (Dome reads the blob-based IR versions 2 to 7; v10 and later describe "
        "weights as Const layers)");
  const XMLElement* layers_el = net->FirstChildElement("layers");
  const XMLElement* edges_el = net->FirstChildElement("edges");
  if (!layers_el || !edges_el) throw Error(where + ": <net> lacks <layers> or <edges>");

  std::map<int, Layer> layers;
  std::set<std::string> names;
  for (const XMLElement* e = layers_el->FirstChildElement("layer"); e;
       e = e->NextSiblingElement("layer")) {
    if (layers.size() >= 256) throw Error(where + ": more than 256 layers");
    Layer l;
    l.id = static_cast<int>(parse_u64(e->Attribute("id"), 1u << 20, where + ": layer id"));
    l.name = e->Attribute("name") ? e->Attribute("name") : "";
    l.type = e->Attribute("type") ? e->Attribute("type") : "";
    l.element = e;
    const std::string at =
        where + ": layer '" + l.name + "' (" + l.type + ", id " + std::to_string(l.id) + ")";
    const char* precision = e->Attribute("precision");
    if (precision && std::strcmp(precision, "FP32") != 0)
      throw Error(at + ": precision " + precision + " is not supported (Dome reads FP32 IR)");
    l.in_ports = ports(e->FirstChildElement("input"), at);
    l.out_ports = ports(e->FirstChildElement("output"), at);
    if (!names.insert(l.name).second)
      throw Error(where + ": two layers are named '" + l.name + "'");
    if (!layers.emplace(l.id, l).second)
      throw Error(where + ": two layers have id " + std::to_string(l.id));
  }
  // Edges: each layer has at most one producer and one consumer (a chain).
  std::map<int, int> next, prev;
  for (const XMLElement* e = edges_el->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    const int from = static_cast<int>(
        parse_u64(e->Attribute("from-layer"), 1u << 20, where + ": edge from-layer"));
    const int to =
        static_cast<int>(parse_u64(e->Attribute("to-layer"), 1u << 20, where + ": edge to-layer"));
    const int from_port = static_cast<int>(
        parse_u64(e->Attribute("from-port"), 1u << 20, where + ": edge from-port"));
    const int to_port =
        static_cast<int>(parse_u64(e->Attribute("to-port"), 1u << 20, where + ": edge to-port"));
    const std::string what = where + ": edge " + std::to_string(from) + " -> " + std::to_string(to);
    if (!layers.count(from) || !layers.count(to))
      throw Error(what + " names a layer that does not exist");
    if (!layers[from].out_ports.count(from_port) || !layers[to].in_ports.count(to_port))
      throw Error(what + " names a port that does not exist");
    if (!next.emplace(from, to).second)
      throw Error(what + ": layer '" + layers[from].name +
                  "' feeds two layers; Dome imports single chains");
    if (!prev.emplace(to, from).second)
      throw Error(what + ": layer '" + layers[to].name +
                  "' has two inputs; Dome imports single chains");
  }
  int start = -1;
  for (const auto& [id, l] : layers)
    if (l.type == "Input") {
      if (start >= 0) throw Error(where + ": more than one Input layer");
      start = id;
    }
  if (start < 0) throw Error(where + ": no Input layer");
  const Layer& input_layer = layers[start];
  if (input_layer.out_ports.size() != 1 || input_layer.out_ports.begin()->second.size() != 4)
    throw Error(where + ": the Input layer must have one N x C x H x W output port");
  const Shape input = per_image(input_layer.out_ports.begin()->second);
  ChainBuilder chain(input, where);
  Blobs blobs(bin_bytes, where);

  std::set<int> visited = {start};
  int cur = start;
  while (next.count(cur)) {
    const int id = next[cur];
    if (!visited.insert(id).second)
      throw Error(where + ": the edges form a cycle through layer id " + std::to_string(id));
    const Layer& l = layers[id];
    const std::string at = where + ": layer '" + l.name + "' (" + l.type + ")";
    if (l.in_ports.size() != 1 || l.out_ports.size() != 1)
      throw Error(at + ": has " + std::to_string(l.in_ports.size()) + " inputs and " +
                  std::to_string(l.out_ports.size()) + " outputs; expected one each");
    if (per_image(l.in_ports.begin()->second) != chain.shape())
      throw Error(at + ": declares input " + shape_to_string(l.in_ports.begin()->second) +
                  ", the chain gives " + shape_to_string(chain.shape()) + " per image");
    Blobs::check_names(l, at);
    Attributes a(l.element->FirstChildElement("data"), at);
    if (l.type == "Convolution") {
      const int k = a.square("kernel", "kernel", 0);
      const int stride = a.square("strides", "stride", 1);
      const int pad = a.square("pads_begin", "pad", 0);
      if (a.has("pads_end") && a.square("pads_end", "pad-end", 0) != pad)
        throw Error(at + ": asymmetric padding is not supported");
      if (a.square("dilations", "dilation", 1) != 1)
        throw Error(at + ": dilation is not supported");
      if (a.integer("group", 1) != 1) throw Error(at + ": grouped convolution is not supported");
      const std::string auto_pad = a.str("auto_pad", "");
      if (!auto_pad.empty() && auto_pad != "explicit" && auto_pad != "valid")
        throw Error(at + ": auto_pad " + auto_pad + " is not supported");
      a.str("stride", "");  // IR v2's legacy N,C,H,W stride list, given with stride-x/-y
      const int64_t out = a.integer("output", 0);
      a.finish();
      if (k <= 0 || out <= 0 || out > 4096 || chain.shape().size() != 3)
        throw Error(at + ": needs kernel and output on a C x H x W input");
      Tensor w = blobs.read(l, "weights", {static_cast<int>(out), chain.shape()[0], k, k}, at);
      Tensor b = blobs.read(l, "biases", {static_cast<int>(out)}, at);
      chain.conv(l.name, std::move(w), std::move(b), stride, pad);
    } else if (l.type == "Pooling") {
      const std::string method = a.str("pool-method", "max");
      if (method != "max")
        throw Error(at + ": pool-method " + method + " is not supported (max only)");
      const int k = a.square("kernel", "kernel", 0);
      const int stride = a.square("strides", "stride", 1);
      if (a.square("pads_begin", "pad", 0) != 0 ||
          (a.has("pads_end") && a.square("pads_end", "pad-end", 0) != 0))
        throw Error(at + ": padded pooling is not supported");
      a.str("exclude-pad", "");  // irrelevant without padding
      a.str("stride", "");
      const std::string rounding = a.str("rounding_type", "floor");
      if (rounding != "floor" && rounding != "ceil")
        throw Error(at + ": rounding_type " + rounding + " is not supported");
      const std::string auto_pad = a.str("auto_pad", "");
      if (!auto_pad.empty() && auto_pad != "explicit" && auto_pad != "valid")
        throw Error(at + ": auto_pad " + auto_pad + " is not supported");
      a.finish();
      chain.maxpool(l.name, k, stride, rounding == "ceil");
    } else if (l.type == "FullyConnected") {
      const int64_t out = a.integer("out-size", 0);
      // Model Optimizer 1.5 writes alpha="0" beta="0" left over from the
      // Gemm it converted; the FullyConnected layer does not use them.
      for (const char* unused : {"alpha", "beta"})
        if (a.str(unused, "0") != "0")
          throw Error(at + ": attribute " + std::string(unused) + " other than 0 is not supported");
      a.finish();
      if (out <= 0 || out > 65536) throw Error(at + ": needs out-size");
      const int in = static_cast<int>(shape_elements(chain.shape()));
      // IR FullyConnected weights are out x in over the channel-major
      // flattened input, as Dome's.
      Tensor w = blobs.read(l, "weights", {static_cast<int>(out), in}, at);
      Tensor b = blobs.read(l, "biases", {static_cast<int>(out)}, at);
      chain.fc(l.name, std::move(w), std::move(b));
    } else if (l.type == "ReLU" ||
               (l.type == "Activation" && a.has("type") && a.str("type", "") == "relu")) {
      // Only a zero slope ("0", "0.0", ...) is a plain ReLU.
      const std::string slope = a.str("negative_slope", "0");
      if (slope.empty() || slope.find_first_not_of("0.") != std::string::npos ||
          slope.find('0') == std::string::npos)
        throw Error(at + ": negative_slope " + slope + " (leaky ReLU) is not supported");
      a.str("engine", "");  // names Caffe's ReLU implementation, no effect
      a.finish();
      chain.activation(LayerType::ReLU, l.name);
    } else if (l.type == "Sigmoid" ||
               (l.type == "Activation" && a.has("type") && a.str("type", "") == "sigmoid")) {
      a.finish();
      chain.activation(LayerType::Sigmoid, l.name);
    } else if (l.type == "SoftMax") {
      if (a.integer("axis", 1) != 1 || chain.shape().size() != 1)
        throw Error(at + ": only a softmax over the features of a flat input is supported");
      a.finish();
      chain.activation(LayerType::Softmax, l.name);
    } else if (l.type == "Reshape" || l.type == "Flatten") {
      const int64_t flat = static_cast<int64_t>(shape_elements(chain.shape()));
      if (l.type == "Flatten") {
        if (a.integer("axis", 1) != 1 || a.integer("end_axis", -1) != -1)
          throw Error(at + ": only axis 1 is supported");
      } else {
        const auto dim = parse_list(a.str("dim", ""), at + ": dim");
        const bool ok = dim.size() == 2 && (dim[0] == -1 || dim[0] == 0 || dim[0] >= 1) &&
                        (dim[1] == flat || (dim[1] == -1 && dim[0] != -1));
        if (!ok)
          throw Error(at + ": only a reshape that flattens each image to " + std::to_string(flat) +
                      " values is supported");
      }
      a.finish();
      chain.flatten(l.name);
    } else {
      throw Error(at + ": layer type " + l.type +
                  " is not supported (supported: Input, Convolution, Pooling, "
                  "FullyConnected, ReLU, Sigmoid, SoftMax, Reshape, Flatten)");
    }
    if (per_image(l.out_ports.begin()->second) != chain.shape())
      throw Error(at + ": declares output " + shape_to_string(l.out_ports.begin()->second) +
                  ", Dome computes " + shape_to_string(chain.shape()) + " per image");
    cur = id;
  }
  for (const auto& [id, l] : layers)
    if (!visited.count(id))
      throw Error(where + ": layer '" + l.name + "' (" + l.type +
                  ") is not on the chain from the Input");

  source["ir_version"] = version;
  source["net_name"] = net->Attribute("name") ? net->Attribute("name") : "";
  if (const XMLElement* meta = net->FirstChildElement("meta_data"))
    if (const XMLElement* mo = meta->FirstChildElement("MO_version"))
      if (mo->Attribute("value")) source["mo_version"] = mo->Attribute("value");
  return assemble(std::move(chain.layers()), input, options, std::move(source), where);
}

}  // namespace dome::import
