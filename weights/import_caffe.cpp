#include "dome/weights/import_caffe.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <map>
#include <set>

#include "dome/engine/error.hpp"
#include "dome_caffe.pb.h"

namespace dome::import {

namespace {

using dome_caffe::BlobProto;
using dome_caffe::LayerParameter;
using dome_caffe::NetParameter;

// Keeps protobuf's first text-format error (line, column, message) for ours.
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (text.empty())
      text = "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) + ": " +
             message;
  }
  std::string text;
};

// True if some line starts (after blanks) with "layers" followed by blanks
// and "{": Caffe's pre-2015 format, whose layer list has that name. A plain
// scan, linear in the text, so a hostile prototxt costs no more.
bool uses_v1_layers(const std::string& text) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && blank(text[i])) ++i;
    if (text.compare(i, 6, "layers") == 0) {
      size_t j = i + 6;
      while (j < text.size() && (blank(text[j]) || text[j] == '\n')) ++j;
      if (j < text.size() && text[j] == '{') return true;
    }
    i = text.find('\n', i);
    if (i == std::string::npos) break;
    ++i;
  }
  return false;
}

NetParameter parse_prototxt(const std::string& text, const std::string& where) {
  if (uses_v1_layers(text))
    throw Error(where +
                ": uses Caffe's V1 'layers' format, which Dome does not read; upgrade it "
                "with Caffe's upgrade_net_proto_text tool");
  NetParameter net;
  google::protobuf::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &net))
    throw Error(where + ": not a Caffe prototxt Dome reads: " +
                (errors.text.empty() ? "parse failed" : errors.text));
  return net;
}

bool is_test_phase_layer(const LayerParameter& l) {
  // Caffe includes a layer in the TEST net unless an include rule names
  // another phase or an exclude rule names TEST.
  bool included = l.include_size() == 0;
  for (const auto& r : l.include())
    if (!r.has_phase() || r.phase() == dome_caffe::TEST) included = true;
  for (const auto& r : l.exclude())
    if (r.has_phase() && r.phase() == dome_caffe::TEST) included = false;
  if (l.has_phase() && l.phase() == dome_caffe::TRAIN) included = false;
  return included;
}

// Blob as a tensor of `want` shape: the blob's own shape (new 'shape' or
// legacy num/channels/height/width) must hold the same values in the same
// order. Caffe stores conv weights OIHW and InnerProduct weights OI.
Tensor blob_tensor(const BlobProto& b, const Shape& want, const std::string& where) {
  std::vector<int64_t> dims;
  if (b.has_shape()) {
    dims.assign(b.shape().dim().begin(), b.shape().dim().end());
  } else {
    for (int64_t d :
         {int64_t{b.num()}, int64_t{b.channels()}, int64_t{b.height()}, int64_t{b.width()}})
      dims.push_back(d);
  }
  if (dims.size() > 4) throw Error(where + ": blob of rank " + std::to_string(dims.size()));
  // Legacy blobs pad the shape with leading 1s (a bias is 1 x 1 x 1 x N).
  std::vector<int64_t> squeezed = dims;
  while (squeezed.size() > want.size() && squeezed.front() == 1) squeezed.erase(squeezed.begin());
  const uint64_t n = checked_elements(squeezed.empty() ? std::vector<int64_t>{1} : squeezed, where);
  if (squeezed != std::vector<int64_t>(want.begin(), want.end()))
    throw Error(where + ": blob shape " + shape_to_string(Shape(dims.begin(), dims.end())) +
                " where the layer needs " + shape_to_string(want));
  Tensor t(want);
  if (static_cast<uint64_t>(b.data_size()) == n) {
    std::copy(b.data().begin(), b.data().end(), t.data());
  } else if (b.data_size() == 0 && static_cast<uint64_t>(b.double_data_size()) == n) {
    for (size_t i = 0; i < n; ++i) t[i] = static_cast<float>(b.double_data(static_cast<int>(i)));
  } else {
    throw Error(where + ": blob holds " + std::to_string(b.data_size() + b.double_data_size()) +
                " values, its shape " + shape_to_string(want) + " needs " + std::to_string(n));
  }
  return t;
}

// One value for a square 2-D parameter given as repeated / _h / _w fields.
int square_param(const google::protobuf::RepeatedField<uint32_t>& values, bool has_h, uint32_t h,
                 bool has_w, uint32_t w, int fallback, const std::string& what,
                 const std::string& where) {
  std::vector<uint32_t> v(values.begin(), values.end());
  if (has_h || has_w) {
    if (!v.empty()) throw Error(where + ": both " + what + " and " + what + "_h/_w are given");
    v = {h, w};
  }
  if (v.empty()) return fallback;
  for (uint32_t x : v)
    if (x != v[0]) throw Error(where + ": non-square " + what + " is not supported");
  if (v.size() > 2) throw Error(where + ": " + what + " for more than two spatial axes");
  if (v[0] > 64) throw Error(where + ": " + what + " " + std::to_string(v[0]) + " out of range");
  return static_cast<int>(v[0]);
}

}  // namespace

WeightFile import_caffe(const std::string& prototxt, const std::string& caffemodel,
                        const ImportOptions& options) {
  return import_caffe_bytes(read_file(prototxt, 16u << 20), read_file(caffemodel), options,
                            prototxt, {{"kind", "caffe"}, {"paths", {prototxt, caffemodel}}});
}

WeightFile import_caffe_bytes(const std::string& prototxt_text, const std::string& caffemodel_bytes,
                              const ImportOptions& options, const std::string& where,
                              nlohmann::json source) {
  const NetParameter net = parse_prototxt(prototxt_text, where);
  NetParameter trained;
  if (caffemodel_bytes.size() > kMaxSourceBytes ||
      !trained.ParseFromArray(caffemodel_bytes.data(), static_cast<int>(caffemodel_bytes.size())))
    throw Error(where + ": the .caffemodel is not a valid binary Caffe NetParameter");
  if (trained.layers_size() > 0 && trained.layer_size() == 0)
    throw Error(where +
                ": the .caffemodel uses Caffe's V1 'layers' format, which Dome does not read; "
                "upgrade it with Caffe's upgrade_net_proto_binary tool");
  std::map<std::string, const LayerParameter*> blobs_by_name;
  for (const auto& l : trained.layer())
    if (l.blobs_size() > 0 && !blobs_by_name.emplace(l.name(), &l).second)
      throw Error(where + ": the .caffemodel has two layers named '" + l.name() + "'");

  // The input: net-level fields or an Input / MemoryData layer.
  Shape input;
  std::string cur;  // name of the blob the chain has reached
  auto set_input = [&](std::vector<int64_t> dims, const std::string& blob, const std::string& at) {
    if (!input.empty()) throw Error(at + ": a second network input; Dome's networks have one");
    if (dims.size() != 4) throw Error(at + ": input shape must be N x C x H x W");
    for (int64_t d : dims)
      if (d <= 0 || d > 4096) throw Error(at + ": bad input dimension " + std::to_string(d));
    input = {static_cast<int>(dims[1]), static_cast<int>(dims[2]), static_cast<int>(dims[3])};
    cur = blob;
  };
  if (net.input_size() > 0) {
    if (net.input_size() != 1)
      throw Error(where + ": the net has " + std::to_string(net.input_size()) + " inputs");
    if (net.input_shape_size() == 1)
      set_input({net.input_shape(0).dim().begin(), net.input_shape(0).dim().end()}, net.input(0),
                where);
    else
      set_input({net.input_dim().begin(), net.input_dim().end()}, net.input(0), where);
  }

  std::set<std::string> names;
  std::unique_ptr<ChainBuilder> chain;
  nlohmann::json skipped = nlohmann::json::array();
  for (const auto& l : net.layer()) {
    const std::string at = where + ": layer '" + l.name() + "' (" + l.type() + ")";
    if (!names.insert(l.name()).second)
      throw Error(where + ": two layers are named '" + l.name() + "'");
    if (!is_test_phase_layer(l)) {
      skipped.push_back(l.name());
      continue;
    }
    const std::string& type = l.type();
    if (type == "Input" || type == "MemoryData") {
      if (l.top_size() < 1) throw Error(at + ": has no top blob");
      if (type == "Input") {
        if (l.input_param().shape_size() != 1) throw Error(at + ": needs exactly one input shape");
        const auto& d = l.input_param().shape(0).dim();
        set_input({d.begin(), d.end()}, l.top(0), at);
      } else {
        const auto& m = l.memory_data_param();
        set_input({int64_t{std::max(1u, m.batch_size())}, m.channels(), m.height(), m.width()},
                  l.top(0), at);
      }
      continue;
    }
    if (input.empty()) throw Error(at + ": comes before the network's input is defined");
    if (!chain) chain = std::make_unique<ChainBuilder>(input, where);
    if (l.bottom_size() != 1 || l.bottom(0) != cur)
      throw Error(at + ": reads " +
                  (l.bottom_size() == 1 ? "blob '" + l.bottom(0) + "'"
                                        : std::to_string(l.bottom_size()) + " blobs") +
                  " but the chain is at blob '" + cur + "'; Dome imports single-chain networks");
    if (l.top_size() != 1)
      throw Error(at + ": has " + std::to_string(l.top_size()) + " tops, expected 1");
    const bool weighted = type == "Convolution" || type == "InnerProduct";
    const LayerParameter* stored = nullptr;
    if (weighted) {
      auto it = blobs_by_name.find(l.name());
      if (it == blobs_by_name.end())
        throw Error(at + ": the .caffemodel holds no weights for this layer");
      stored = it->second;
    }
    if (type == "Convolution") {
      const auto& p = l.convolution_param();
      const int k = square_param(p.kernel_size(), p.has_kernel_h(), p.kernel_h(), p.has_kernel_w(),
                                 p.kernel_w(), 0, "kernel_size", at);
      const int stride = square_param(p.stride(), p.has_stride_h(), p.stride_h(), p.has_stride_w(),
                                      p.stride_w(), 1, "stride", at);
      const int pad =
          square_param(p.pad(), p.has_pad_h(), p.pad_h(), p.has_pad_w(), p.pad_w(), 0, "pad", at);
      for (uint32_t d : p.dilation())
        if (d != 1) throw Error(at + ": dilation " + std::to_string(d) + " is not supported");
      if (p.group() != 1)
        throw Error(at + ": grouped convolution (group " + std::to_string(p.group()) +
                    ") is not supported");
      if (p.axis() != 1)
        throw Error(at + ": axis " + std::to_string(p.axis()) + " is not supported");
      if (k <= 0 || p.num_output() == 0 || p.num_output() > 4096)
        throw Error(at + ": needs kernel_size and num_output");
      if (chain->shape().size() != 3) throw Error(at + ": convolution of a flat input");
      const int out = static_cast<int>(p.num_output());
      const int expected_blobs = p.bias_term() ? 2 : 1;
      if (stored->blobs_size() != expected_blobs)
        throw Error(at + ": the .caffemodel has " + std::to_string(stored->blobs_size()) +
                    " blobs, expected " + std::to_string(expected_blobs));
      Tensor w = blob_tensor(stored->blobs(0), {out, chain->shape()[0], k, k}, at + " weights");
      Tensor b = p.bias_term() ? blob_tensor(stored->blobs(1), {out}, at + " bias") : Tensor();
      chain->conv(l.name(), std::move(w), std::move(b), stride, pad);
    } else if (type == "Pooling") {
      const auto& p = l.pooling_param();
      if (p.pool() != dome_caffe::PoolingParameter::MAX)
        throw Error(at + ": only MAX pooling is supported, not " +
                    dome_caffe::PoolingParameter::PoolMethod_Name(p.pool()));
      if (p.global_pooling()) throw Error(at + ": global pooling is not supported");
      if (p.pad() != 0 || p.pad_h() != 0 || p.pad_w() != 0)
        throw Error(at + ": padded pooling is not supported");
      google::protobuf::RepeatedField<uint32_t> ks, ss;
      if (p.has_kernel_size()) ks.Add(p.kernel_size());
      if (p.has_stride()) ss.Add(p.stride());
      const int k = square_param(ks, p.has_kernel_h(), p.kernel_h(), p.has_kernel_w(), p.kernel_w(),
                                 0, "kernel_size", at);
      const int s = square_param(ss, p.has_stride_h(), p.stride_h(), p.has_stride_w(), p.stride_w(),
                                 1, "stride", at);
      // Caffe rounds the pooled size up.
      chain->maxpool(l.name(), k, s, true);
    } else if (type == "InnerProduct") {
      const auto& p = l.inner_product_param();
      if (p.axis() != 1)
        throw Error(at + ": axis " + std::to_string(p.axis()) + " is not supported");
      if (p.num_output() == 0 || p.num_output() > 65536) throw Error(at + ": needs num_output");
      const int out = static_cast<int>(p.num_output());
      const int in = static_cast<int>(shape_elements(chain->shape()));
      const int expected_blobs = p.bias_term() ? 2 : 1;
      if (stored->blobs_size() != expected_blobs)
        throw Error(at + ": the .caffemodel has " + std::to_string(stored->blobs_size()) +
                    " blobs, expected " + std::to_string(expected_blobs));
      // Caffe flattens C x H x W channel-major, as Dome does; its weight is
      // out x in, or in x out with transpose: true.
      Tensor w = blob_tensor(stored->blobs(0), p.transpose() ? Shape{in, out} : Shape{out, in},
                             at + " weights");
      if (p.transpose()) {
        Tensor t({out, in});
        for (int i = 0; i < in; ++i)
          for (int o = 0; o < out; ++o)
            t[static_cast<size_t>(o) * in + i] = w[static_cast<size_t>(i) * out + o];
        w = std::move(t);
      }
      Tensor b = p.bias_term() ? blob_tensor(stored->blobs(1), {out}, at + " bias") : Tensor();
      chain->fc(l.name(), std::move(w), std::move(b));
    } else if (type == "ReLU") {
      if (l.relu_param().negative_slope() != 0.f)
        throw Error(at + ": leaky ReLU (negative_slope) is not supported");
      chain->activation(LayerType::ReLU, l.name());
    } else if (type == "Sigmoid") {
      chain->activation(LayerType::Sigmoid, l.name());
    } else if (type == "Softmax") {
      if (l.softmax_param().axis() != 1 || chain->shape().size() != 1)
        throw Error(at + ": only a softmax over the features of a flat input is supported");
      chain->activation(LayerType::Softmax, l.name());
    } else if (type == "Dropout") {
      // Identity in the TEST phase.
    } else {
      throw Error(at + ": layer type " + type +
                  " is not supported (supported: Input, MemoryData, "
                  "Convolution, Pooling, InnerProduct, ReLU, Sigmoid, Softmax, Dropout)");
    }
    cur = l.top(0);
  }
  if (!chain) throw Error(where + ": the network has no layers after its input");
  source["net_name"] = net.name();
  if (!skipped.empty()) source["skipped_train_only_layers"] = skipped;
  return assemble(std::move(chain->layers()), input, options, std::move(source), where);
}

}  // namespace dome::import
