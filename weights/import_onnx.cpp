#include "dome/weights/import_onnx.hpp"

#include <cstring>
#include <map>
#include <set>

#include "dome/engine/error.hpp"
#include "dome_onnx.pb.h"

namespace dome::import {

namespace {

using dome_onnx::AttributeProto;
using dome_onnx::NodeProto;
using dome_onnx::TensorProto;

const char* onnx_dtype_name(int t) {
  static const char* names[] = {"UNDEFINED",  "FLOAT",   "UINT8",  "INT8",   "UINT16",
                                "INT16",      "INT32",   "INT64",  "STRING", "BOOL",
                                "FLOAT16",    "DOUBLE",  "UINT32", "UINT64", "COMPLEX64",
                                "COMPLEX128", "BFLOAT16"};
  return t >= 0 && t < 17 ? names[t] : "unknown";
}

// A graph's constant values: initializers and Constant nodes' outputs.
class Constants {
 public:
  explicit Constants(std::string where) : where_(std::move(where)) {}

  void add(const TensorProto& t, const std::string& name, const std::string& what) {
    if (name.empty()) throw Error(where_ + ": " + what + " without a name");
    if (!map_.emplace(name, &t).second)
      throw Error(where_ + ": two constants are named '" + name + "' (duplicate names)");
  }
  bool has(const std::string& name) const { return map_.count(name) != 0; }
  const TensorProto& at(const std::string& name, const std::string& node) const {
    auto it = map_.find(name);
    if (it == map_.end())
      throw Error(node + ": input '" + name + "' must be an initializer (a constant), it is not");
    return *it->second;
  }

  // Float tensor with its declared dims; refuses other dtypes and external
  // or inconsistent data, checking sizes before allocating.
  Tensor floats(const std::string& name, const std::string& node) const {
    const TensorProto& t = at(name, node);
    const std::string w = node + ": tensor '" + name + "'";
    if (t.data_location() == TensorProto::EXTERNAL || t.external_data_size() > 0)
      throw Error(w + " keeps its data in an external file, which Dome does not read");
    if (t.has_segment()) throw Error(w + " is segmented, which Dome does not read");
    if (t.data_type() != TensorProto::FLOAT)
      throw Error(w + " has dtype " + onnx_dtype_name(t.data_type()) +
                  "; Dome imports FLOAT weights only");
    std::vector<int64_t> dims(t.dims().begin(), t.dims().end());
    if (dims.size() > 4) throw Error(w + ": rank " + std::to_string(dims.size()) + " > 4");
    const uint64_t n = checked_elements(dims, w);
    Shape shape(dims.begin(), dims.end());
    if (shape.empty()) shape = {1};
    if (t.has_raw_data()) {
      if (t.raw_data().size() != n * 4)
        throw Error(w + ": raw data of " + std::to_string(t.raw_data().size()) + " bytes, shape " +
                    shape_to_string(shape) + " needs " + std::to_string(n * 4));
      Tensor out(shape);
      std::memcpy(out.data(), t.raw_data().data(), n * 4);
      return out;
    }
    if (static_cast<uint64_t>(t.float_data_size()) != n)
      throw Error(w + ": " + std::to_string(t.float_data_size()) + " values, shape " +
                  shape_to_string(shape) + " needs " + std::to_string(n));
    Tensor out(shape);
    std::copy(t.float_data().begin(), t.float_data().end(), out.data());
    return out;
  }

  std::vector<int64_t> ints(const std::string& name, const std::string& node) const {
    const TensorProto& t = at(name, node);
    const std::string w = node + ": tensor '" + name + "'";
    if (t.data_type() != TensorProto::INT64)
      throw Error(w + " has dtype " + onnx_dtype_name(t.data_type()) + ", expected INT64");
    if (t.dims_size() > 1 || (t.dims_size() == 1 && (t.dims(0) < 0 || t.dims(0) > 8)))
      throw Error(w + ": expected a short 1-D shape tensor");
    const size_t n = t.dims_size() == 0 ? 1 : static_cast<size_t>(t.dims(0));
    std::vector<int64_t> v;
    if (t.has_raw_data()) {
      if (t.raw_data().size() != n * 8) throw Error(w + ": raw data size does not match its shape");
      v.resize(n);
      std::memcpy(v.data(), t.raw_data().data(), n * 8);
    } else {
      if (static_cast<size_t>(t.int64_data_size()) != n)
        throw Error(w + ": value count does not match its shape");
      v.assign(t.int64_data().begin(), t.int64_data().end());
    }
    return v;
  }

 private:
  std::string where_;
  std::map<std::string, const TensorProto*> map_;
};

// A node's attributes by name, each read once; finish() refuses any that were
// not asked for, so an attribute Dome does not implement is never skipped.
class Attributes {
 public:
  Attributes(const NodeProto& node, std::string where) : where_(std::move(where)) {
    for (const auto& a : node.attribute())
      if (!map_.emplace(a.name(), &a).second)
        throw Error(where_ + ": attribute '" + a.name() + "' given twice");
  }
  int64_t i(const std::string& name, int64_t fallback) {
    const AttributeProto* a = take(name);
    return a ? a->i() : fallback;
  }
  float f(const std::string& name, float fallback) {
    const AttributeProto* a = take(name);
    return a ? a->f() : fallback;
  }
  std::string s(const std::string& name, const std::string& fallback) {
    const AttributeProto* a = take(name);
    return a ? a->s() : fallback;
  }
  std::vector<int64_t> ints(const std::string& name) {
    const AttributeProto* a = take(name);
    if (!a) return {};
    if (a->ints_size() > 8) throw Error(where_ + ": attribute '" + name + "' has too many values");
    return {a->ints().begin(), a->ints().end()};
  }
  const TensorProto* tensor(const std::string& name) {
    const AttributeProto* a = take(name);
    return a && a->has_t() ? &a->t() : nullptr;
  }
  void finish() {
    for (const auto& [name, a] : map_)
      if (!used_.count(name)) throw Error(where_ + ": attribute '" + name + "' is not supported");
  }

 private:
  const AttributeProto* take(const std::string& name) {
    used_.insert(name);
    auto it = map_.find(name);
    return it == map_.end() ? nullptr : it->second;
  }
  std::string where_;
  std::map<std::string, const AttributeProto*> map_;
  std::set<std::string> used_;
};

// All values equal to `want` (or the list empty).
bool all_equal(const std::vector<int64_t>& v, int64_t want) {
  for (int64_t x : v)
    if (x != want) return false;
  return true;
}

// Square 2-D value from a kernel_shape / strides attribute.
int square(const std::vector<int64_t>& v, int fallback, const std::string& what,
           const std::string& where) {
  if (v.empty()) return fallback;
  if (v.size() != 2 || v[0] != v[1] || v[0] <= 0 || v[0] > 64)
    throw Error(where + ": " + what + " must be two equal values in 1..64");
  return static_cast<int>(v[0]);
}

void check_auto_pad(Attributes& a, const std::string& where) {
  const std::string p = a.s("auto_pad", "NOTSET");
  if (p != "NOTSET" && p != "VALID") throw Error(where + ": auto_pad " + p + " is not supported");
}

Tensor transpose2d(const Tensor& t) {
  Tensor out({t.dim(1), t.dim(0)});
  for (int r = 0; r < t.dim(0); ++r)
    for (int c = 0; c < t.dim(1); ++c)
      out[static_cast<size_t>(c) * t.dim(0) + r] = t[static_cast<size_t>(r) * t.dim(1) + c];
  return out;
}

// The same values as a 1-D tensor.
Tensor flat_copy(const Tensor& t) {
  Tensor out({static_cast<int>(t.size())});
  std::copy(t.data(), t.data() + t.size(), out.data());
  return out;
}

}  // namespace

WeightFile import_onnx(const std::string& path, const ImportOptions& options) {
  return import_onnx_bytes(read_file(path), options, path, {{"kind", "onnx"}, {"paths", {path}}});
}

WeightFile import_onnx_bytes(const std::string& bytes, const ImportOptions& options,
                             const std::string& where, nlohmann::json source) {
  dome_onnx::ModelProto model;
  if (bytes.size() > kMaxSourceBytes ||
      !model.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    throw Error(where + ": not a valid ONNX model (protobuf ModelProto parse failed)");
  if (!model.has_graph()) throw Error(where + ": ONNX model has no graph");
  int64_t opset = -1;
  for (const auto& o : model.opset_import()) {
    if (o.domain().empty() || o.domain() == "ai.onnx")
      opset = o.version();
    else
      throw Error(where + ": uses operator set domain '" + o.domain() +
                  "', which Dome does not support");
  }
  if (opset < kOnnxMinOpset || opset > kOnnxMaxOpset)
    throw Error(where + ": opset " + std::to_string(opset) + " is outside the supported " +
                std::to_string(kOnnxMinOpset) + ".." + std::to_string(kOnnxMaxOpset));
  const auto& g = model.graph();

  Constants constants(where);
  for (const auto& t : g.initializer()) constants.add(t, t.name(), "initializer");
  for (const auto& n : g.node())
    if (n.op_type() == "Constant") {
      if (n.output_size() != 1)
        throw Error(where + ": Constant node '" + n.name() + "' must have one output");
      const TensorProto* t = nullptr;
      for (const auto& a : n.attribute())
        if (a.name() == "value" && a.has_t()) t = &a.t();
      if (!t || n.attribute_size() != 1)
        throw Error(where + ": Constant node '" + n.name() +
                    "': only a 'value' tensor is supported");
      constants.add(*t, n.output(0), "Constant node");
    }

  // Values and who produces them; every name produced once.
  std::map<std::string, int> producer;
  for (int i = 0; i < g.node_size(); ++i)
    for (const auto& out : g.node(i).output()) {
      if (out.empty()) continue;
      if (constants.has(out) && g.node(i).op_type() != "Constant")
        throw Error(where + ": value '" + out + "' is both a constant and the output of node '" +
                    g.node(i).name() + "'");
      if (!producer.emplace(out, i).second)
        throw Error(where + ": value '" + out + "' is produced by two nodes ('" +
                    g.node(producer[out]).name() + "' and '" + g.node(i).name() + "')");
    }
  std::vector<const dome_onnx::ValueInfoProto*> inputs;
  for (const auto& in : g.input())
    if (!constants.has(in.name())) inputs.push_back(&in);
  if (inputs.size() != 1 || g.output_size() != 1)
    throw Error(where + ": the graph has " + std::to_string(inputs.size()) + " data inputs and " +
                std::to_string(g.output_size()) + " outputs; Dome's networks have one of each");
  const auto& in = *inputs[0];
  const std::string out_name = g.output(0).name();

  // Input {N, C, H, W} with static C, H, W.
  const auto& tt = in.type().tensor_type();
  if (tt.elem_type() != TensorProto::FLOAT)
    throw Error(where + ": input '" + in.name() + "' has dtype " + onnx_dtype_name(tt.elem_type()) +
                "; Dome's networks take FLOAT");
  if (tt.shape().dim_size() != 4)
    throw Error(where + ": input '" + in.name() + "' has rank " +
                std::to_string(tt.shape().dim_size()) + ", expected N x C x H x W");
  Shape input;
  for (int d = 1; d < 4; ++d) {
    const auto& dim = tt.shape().dim(d);
    if (!dim.has_dim_value() || dim.dim_value() <= 0 || dim.dim_value() > 4096)
      throw Error(where + ": input '" + in.name() + "' dimension " + std::to_string(d) +
                  " must be a fixed size (C, H and W are part of the model)");
    input.push_back(static_cast<int>(dim.dim_value()));
  }
  const int64_t batch = tt.shape().dim(0).has_dim_value() ? tt.shape().dim(0).dim_value() : -1;

  // Consumers of each value (data and constant inputs alike).
  std::map<std::string, std::vector<int>> consumers;
  for (int i = 0; i < g.node_size(); ++i)
    for (const auto& v : g.node(i).input())
      if (!v.empty()) consumers[v].push_back(i);

  ChainBuilder chain(input, where);
  std::vector<bool> visited(static_cast<size_t>(g.node_size()), false);
  SourceLayer* pending_matmul = nullptr;  // MatMul awaiting its Add (bias)
  std::string cur = in.name();
  // Each step visits a new node, so the walk ends after at most node_size steps.
  while (cur != out_name) {
    const auto& users = consumers[cur];
    if (users.size() != 1)
      throw Error(where + ": value '" + cur + "' feeds " + std::to_string(users.size()) +
                  " nodes; Dome imports a single chain from input to output" +
                  (users.empty() ? " (the chain ends before the graph output)" : ""));
    const int ni = users[0];
    const NodeProto& n = g.node(ni);
    const std::string name = n.name().empty() ? n.op_type() + "#" + std::to_string(ni) : n.name();
    const std::string at = where + ": node '" + name + "' (" + n.op_type() + ")";
    if (visited[static_cast<size_t>(ni)]) throw Error(at + ": the graph has a cycle");
    visited[static_cast<size_t>(ni)] = true;
    if (!n.domain().empty() && n.domain() != "ai.onnx")
      throw Error(at + ": operator domain '" + n.domain() + "' is not supported");
    // Add is commutative: PyTorch may put the bias first.
    std::vector<std::string> ins(n.input().begin(), n.input().end());
    if (n.op_type() == "Add" && ins.size() == 2 && ins[1] == cur) std::swap(ins[0], ins[1]);
    if (ins.empty() || ins[0] != cur)
      throw Error(at + ": takes '" + cur + "' as a secondary input; only chains are supported");
    if (n.output_size() < 1 || n.output(0).empty()) throw Error(at + ": has no output");
    for (int k = 1; k < n.output_size(); ++k)
      if (!n.output(k).empty() && !consumers[n.output(k)].empty())
        throw Error(at + ": its output " + std::to_string(k) + " ('" + n.output(k) +
                    "') is used, Dome computes only the first");
    for (size_t k = 1; k < ins.size(); ++k)
      if (!ins[k].empty() && !constants.has(ins[k]))
        throw Error(at + ": input '" + ins[k] +
                    "' is not a constant; only weights may be secondary inputs");
    Attributes a(n, at);
    const std::string& op = n.op_type();
    if (pending_matmul && op != "Add") pending_matmul = nullptr;
    if (op == "Conv") {
      if (n.input_size() < 2) throw Error(at + ": needs a weight input");
      Tensor w = constants.floats(n.input(1), at);
      Tensor b =
          n.input_size() > 2 && !n.input(2).empty() ? constants.floats(n.input(2), at) : Tensor();
      const std::vector<int64_t> ks = a.ints("kernel_shape");
      if (!ks.empty() &&
          (w.rank() != 4 || ks.size() != 2 || ks[0] != w.dim(2) || ks[1] != w.dim(3)))
        throw Error(at + ": kernel_shape does not match the weight " + shape_to_string(w.shape()));
      const int stride = square(a.ints("strides"), 1, "strides", at);
      const std::vector<int64_t> pads = a.ints("pads");
      if (!pads.empty() &&
          (pads.size() != 4 || !all_equal(pads, pads[0]) || pads[0] < 0 || pads[0] > 64))
        throw Error(at + ": pads must be four equal values (symmetric padding)");
      if (!all_equal(a.ints("dilations"), 1))
        throw Error(at + ": dilations other than 1 are not supported");
      if (a.i("group", 1) != 1) throw Error(at + ": grouped convolution is not supported");
      check_auto_pad(a, at);
      a.finish();
      chain.conv(name, std::move(w), std::move(b), stride,
                 pads.empty() ? 0 : static_cast<int>(pads[0]));
    } else if (op == "MaxPool") {
      const int k = square(a.ints("kernel_shape"), 0, "kernel_shape", at);
      const int stride = square(a.ints("strides"), 1, "strides", at);
      if (!all_equal(a.ints("pads"), 0)) throw Error(at + ": padded pooling is not supported");
      if (!all_equal(a.ints("dilations"), 1))
        throw Error(at + ": dilations other than 1 are not supported");
      if (a.i("storage_order", 0) != 0) throw Error(at + ": storage_order 1 is not supported");
      const bool ceil = a.i("ceil_mode", 0) != 0;
      check_auto_pad(a, at);
      a.finish();
      chain.maxpool(name, k, stride, ceil);
    } else if (op == "Relu" || op == "Sigmoid") {
      a.finish();
      chain.activation(op == "Relu" ? LayerType::ReLU : LayerType::Sigmoid, name);
    } else if (op == "Softmax") {
      // On the 2-D N x F output every opset's softmax is over F.
      const int64_t axis = a.i("axis", opset < 13 ? 1 : -1);
      a.finish();
      if (chain.shape().size() != 1 || (axis != 1 && axis != -1))
        throw Error(at + ": only a softmax over the features of a flat N x F tensor is supported");
      chain.activation(LayerType::Softmax, name);
    } else if (op == "Flatten") {
      if (a.i("axis", 1) != 1) throw Error(at + ": only axis 1 (keep the batch) is supported");
      a.finish();
      chain.flatten(name);
    } else if (op == "Reshape") {
      if (n.input_size() != 2) throw Error(at + ": needs a shape input");
      if (a.i("allowzero", 0) != 0) throw Error(at + ": allowzero is not supported");
      a.finish();
      const std::vector<int64_t> s = constants.ints(n.input(1), at);
      const int64_t flat = static_cast<int64_t>(shape_elements(chain.shape()));
      // Accepted: flattening each image, [-1, C*H*W], [0 | N, -1], [0 | N, C*H*W].
      const bool ok =
          s.size() == 2 &&
          ((s[0] == -1 && s[1] == flat) ||
           ((s[0] == 0 || (batch > 0 && s[0] == batch)) && (s[1] == -1 || s[1] == flat)));
      if (!ok)
        throw Error(at + ": only a reshape that flattens each image to " + std::to_string(flat) +
                    " values is supported");
      chain.flatten(name);
    } else if (op == "Gemm") {
      if (n.input_size() < 2) throw Error(at + ": needs a weight input");
      if (a.i("transA", 0) != 0) throw Error(at + ": transA is not supported");
      const bool trans_b = a.i("transB", 0) != 0;
      const float alpha = a.f("alpha", 1.f), beta = a.f("beta", 1.f);
      a.finish();
      if (chain.shape().size() != 1)
        throw Error(at + ": Gemm of a 4-D tensor (the graph lacks a Flatten)");
      Tensor w = constants.floats(n.input(1), at);
      if (w.rank() != 2) throw Error(at + ": weight " + shape_to_string(w.shape()) + " is not 2-D");
      // Gemm computes A * B' (transB = 1, PyTorch's Linear: B is OI already)
      // or A * B (B is IO: transposed to Dome's OI).
      if (!trans_b) w = transpose2d(w);
      Tensor b;
      if (n.input_size() > 2 && !n.input(2).empty()) {
        b = constants.floats(n.input(2), at);
        if (b.rank() == 2 && b.dim(0) == 1) b = flat_copy(b);
      }
      for (size_t i = 0; i < w.size(); ++i) w[i] *= alpha;
      for (size_t i = 0; i < b.size(); ++i) b[i] *= beta;
      chain.fc(name, std::move(w), std::move(b));
    } else if (op == "MatMul") {
      a.finish();
      if (chain.shape().size() != 1)
        throw Error(at + ": MatMul of a 4-D tensor (the graph lacks a Flatten)");
      Tensor w = constants.floats(n.input(1), at);
      if (w.rank() != 2) throw Error(at + ": weight " + shape_to_string(w.shape()) + " is not 2-D");
      chain.fc(name, transpose2d(w), Tensor());  // x * W, W is IO
      pending_matmul = &chain.layers().back();
    } else if (op == "Add") {
      a.finish();
      if (!pending_matmul) throw Error(at + ": Add is supported only as the bias of a MatMul");
      Tensor b = constants.floats(ins[1], at);
      if (b.size() != static_cast<size_t>(pending_matmul->out) ||
          (b.rank() == 2 && b.dim(0) != 1) || b.rank() > 2)
        throw Error(at + ": bias " + shape_to_string(b.shape()) + " does not match the MatMul's " +
                    std::to_string(pending_matmul->out) + " outputs");
      std::copy(b.data(), b.data() + b.size(), pending_matmul->bias.data());
      pending_matmul = nullptr;
    } else if (op == "Identity" || op == "Dropout") {
      // Inference-time identities (Dropout's ratio / training_mode inputs
      // and attributes do not matter outside training).
      if (op == "Dropout") {
        a.f("ratio", 0.5f);
        a.i("seed", 0);
      }
      a.finish();
    } else {
      throw Error(at + ": operator " + op +
                  " is not supported (supported: Conv, MaxPool, Relu, Sigmoid, "
                  "Softmax, Flatten, Reshape, Gemm, MatMul, Add, Identity, Dropout)");
    }
    cur = n.output(0);
  }
  if (!consumers[out_name].empty())
    throw Error(where + ": the graph output '" + out_name + "' also feeds other nodes");
  for (int i = 0; i < g.node_size(); ++i)
    if (!visited[static_cast<size_t>(i)] && g.node(i).op_type() != "Constant")
      throw Error(where + ": node '" + g.node(i).name() + "' (" + g.node(i).op_type() +
                  ") is not on the chain from input to output");

  source["opset"] = opset;
  source["ir_version"] = model.ir_version();
  source["producer"] = model.producer_name() + " " + model.producer_version();
  source["graph"] = g.name();
  return assemble(std::move(chain.layers()), input, options, std::move(source), where);
}

}  // namespace dome::import
