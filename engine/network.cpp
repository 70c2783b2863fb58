#include "dome/engine/network.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "dome/engine/error.hpp"
#include "dome/engine/kernels/bf16.hpp"
#include "dome/engine/kernels/reference.hpp"
#include "dome/engine/kernels/simd.hpp"

namespace dome {

namespace {

// Batch-stage fully connected layers split their rows into chunks of this
// many images (a multiple of every gemm tile height) for load balance.
constexpr int kGemmRowChunk = 96;

struct ImageStep {
  enum class Kind { Conv, Pool, Relu } kind = Kind::Conv;
  Shape in, out;  // C, H, W per image
  // Conv (with optional fused ReLU and 2x2/2 max pool).
  LayerDesc layer;
  bool relu = false;
  bool pool2 = false;
  bool fast = false;  // SIMD flat kernel
  bool bf16 = false;  // ... with bf16 operands (NetworkOptions::bf16)
  bool wino = false;  // Winograd F(4x4, 5x5) instead (bias, ReLU, pool inside)
  Tensor weight, bias, packed;
  simd::WinoGeom wgeom{};
  std::vector<uint32_t> packed_bf16;
  simd::ConvGeom geom{};
  // Pool
  int pool_kernel = 0, pool_stride = 0;
};

struct BatchStep {
  enum class Kind { FullyConnected, Relu, Softmax, Sigmoid } kind = Kind::Relu;
  int in = 0, out = 0;
  bool relu = false;
  Tensor weight, bias;         // reference path
  Tensor packed, bias_padded;  // SIMD path
  int panels = 0;
  long ld_out = 0;  // row stride of this step's output buffer
};

size_t elems(const Shape& s) { return shape_elements(s); }

}  // namespace

struct Network::Plan {
  ModelDesc model;
  Isa isa = Isa::Scalar;
  const simd::KernelSet* ks = nullptr;
  std::vector<ImageStep> image_steps;
  std::vector<BatchStep> batch_steps;
  size_t image_out = 0;     // floats per image leaving the per-image stage
  size_t flat_scratch = 0;  // per-thread conv scratch
  size_t act_scratch = 0;   // per-thread ping-pong activation buffers
  size_t pair_scratch = 0;  // per-thread bf16 pair planes
  bool bf16 = false;
  bool wino = false;
  int outputs = 0;
};

struct Network::Workspace {
  int batch_capacity = 0;
  Tensor stage_out;                          // N x image_out
  std::vector<Tensor> batch_bufs;            // one per batch step that writes a new buffer
  std::vector<Tensor> flat, act0, act1;      // per thread
  std::vector<std::vector<uint32_t>> pairs;  // per thread, bf16 path
};

namespace {

const Tensor& weight_of(const std::map<std::string, Tensor>& weights, const std::string& name,
                        const Shape& shape, const std::string& model) {
  auto it = weights.find(name);
  if (it == weights.end()) throw Error("model '" + model + "': missing tensor '" + name + "'");
  if (it->second.shape() != shape)
    throw Error("model '" + model + "': tensor '" + name + "' has shape " +
                shape_to_string(it->second.shape()) + ", expected " + shape_to_string(shape));
  return it->second;
}

void pack_conv(ImageStep& s, const simd::KernelSet& ks) {
  const LayerDesc& l = s.layer;
  const int K = l.kernel;
  const int Q = simd::conv_tile_q(l.out);
  const int groups = (l.out + Q - 1) / Q;
  simd::ConvGeom& g = s.geom;
  g.C = s.in[0];
  g.H = s.in[1];
  g.W = s.in[2];
  g.K = K;
  g.OH = g.H - K + 1;
  g.OW = g.W - K + 1;
  g.Q = Q;
  g.groups = groups;
  const int flat_len = (g.OH - 1) * g.W + g.OW;
  g.nvec = (flat_len + ks.lanes - 1) / ks.lanes;
  g.cstride = g.nvec * ks.lanes;
  // src = OIHW; dst = [group][c][ky*K+kx][q], o = group*Q + q, zero padded.
  s.packed = Tensor({groups, g.C, K * K, Q});
  s.packed.fill(0.f);
  for (int o = 0; o < l.out; ++o)
    for (int c = 0; c < g.C; ++c)
      for (int t = 0; t < K * K; ++t)
        s.packed[((static_cast<size_t>(o / Q) * g.C + c) * K * K + t) * Q + o % Q] =
            s.weight[(static_cast<size_t>(o) * g.C + c) * K * K + t];
}

// Auto: Winograd where its fixed costs (transforms, output channels padded to
// the gemm panel) are small against the 6.25x fewer multiplies: 5x5 with
// >= 16 input and >= 32 output channels (conv2 of LeNet-C and PSN-196;
// measured in docs/engine.md). conv1 of LeNet-15 (15 -> 20) does not pay.
bool use_winograd(const LayerDesc& l, int C, ConvAlgo algo) {
  if (l.kernel != 5 || l.stride != 1 || l.pad != 0) return false;
  if (algo == ConvAlgo::Winograd) return true;
  return algo == ConvAlgo::Auto && C >= 16 && l.out >= 32;
}

void pack_winograd(ImageStep& s, const simd::KernelSet& ks) {
  s.wgeom = simd::wino_geom(s.in[0], s.in[1], s.in[2], s.layer.out, ks.gemm_nr, s.pool2, s.relu);
  s.packed = Tensor({simd::kWinoXi * s.wgeom.panels, s.wgeom.C, ks.gemm_nr});
  simd::wino_pack(s.weight.data(), s.wgeom, s.packed.data());
}

void pack_fc(BatchStep& s, const simd::KernelSet& ks) {
  const int NR = ks.gemm_nr;
  s.panels = (s.out + NR - 1) / NR;
  // src = OI (out x in); dst = [panel][k][j], o = panel*NR + j, zero padded.
  s.packed = Tensor({s.panels, s.in, NR});
  s.packed.fill(0.f);
  for (int o = 0; o < s.out; ++o)
    for (int k = 0; k < s.in; ++k)
      s.packed[(static_cast<size_t>(o / NR) * s.in + k) * NR + o % NR] =
          s.weight[static_cast<size_t>(o) * s.in + k];
  s.bias_padded = Tensor({s.panels * NR});
  s.bias_padded.fill(0.f);
  std::copy(s.bias.data(), s.bias.data() + s.out, s.bias_padded.data());
  s.ld_out = static_cast<long>(s.panels) * NR;
}

std::shared_ptr<Network::Plan> compile(const ModelDesc& model,
                                       const std::map<std::string, Tensor>& weights, Isa isa,
                                       bool bf16, ConvAlgo algo) {
  bf16 = bf16 && isa == Isa::Avx512 && simd::bf16_supported();
  auto plan = std::make_shared<Network::Plan>();
  plan->model = model;
  plan->isa = isa;
  if (!cpu_supports(isa))
    throw Error(std::string("ISA ") + isa_name(isa) + " is not supported by this CPU");
  plan->ks = simd::kernel_set(isa);
  const auto shapes = model.layer_output_shapes();
  plan->outputs = model.output_size();

  Shape cur = model.input;
  size_t i = 0;
  const size_t n = model.layers.size();
  // Per-image stage: everything before the first fully connected layer.
  for (; i < n && model.layers[i].type != LayerType::FullyConnected; ++i) {
    const LayerDesc& l = model.layers[i];
    ImageStep s;
    s.in = cur;
    if (l.type == LayerType::Conv) {
      s.kind = ImageStep::Kind::Conv;
      s.layer = l;
      s.weight =
          weight_of(weights, l.name + ".weight", {l.out, l.in, l.kernel, l.kernel}, model.name);
      s.bias = weight_of(weights, l.name + ".bias", {l.out}, model.name);
      Shape out = shapes[i];
      if (i + 1 < n && model.layers[i + 1].type == LayerType::ReLU) {
        s.relu = true;
        ++i;
      }
      const bool unit = l.stride == 1 && l.pad == 0;
      if (i + 1 < n && model.layers[i + 1].type == LayerType::MaxPool &&
          model.layers[i + 1].kernel == 2 && model.layers[i + 1].stride == 2) {
        s.pool2 = true;
        ++i;
        out = shapes[i];
      }
      s.fast = plan->ks && unit && (l.kernel == 3 || l.kernel == 5);
      s.wino = s.fast && use_winograd(l, cur[0], algo);
      if (s.wino) {
        pack_winograd(s, *plan->ks);
        plan->wino = true;
        plan->flat_scratch = std::max(plan->flat_scratch, simd::wino_scratch_floats(s.wgeom));
      } else if (s.fast) {
        pack_conv(s, *plan->ks);
      }
      if (s.fast && !s.wino && bf16) {
        s.bf16 = plan->bf16 = true;
        const int pairs = (s.geom.C + 1) / 2;
        s.packed_bf16.resize(static_cast<size_t>(s.geom.groups) * pairs * l.kernel * l.kernel *
                             s.geom.Q);
        simd::pack_conv_bf16(s.weight.data(), l.out, s.geom.C, l.kernel, s.geom.Q,
                             s.packed_bf16.data());
        // Pair planes plus one vector of slack the flat kernel may read.
        plan->pair_scratch =
            std::max(plan->pair_scratch, static_cast<size_t>(pairs) * s.geom.H * s.geom.W + 64);
      }
      s.out = out;
      const size_t conv_out = elems({l.out, (cur[1] + 2 * l.pad - l.kernel) / l.stride + 1,
                                     (cur[2] + 2 * l.pad - l.kernel) / l.stride + 1});
      size_t flat = conv_out;
      if (s.fast && !s.wino)
        flat = std::max(flat, static_cast<size_t>(s.geom.groups) * s.geom.Q * s.geom.cstride);
      plan->flat_scratch = std::max(plan->flat_scratch, flat);
    } else if (l.type == LayerType::MaxPool) {
      s.kind = ImageStep::Kind::Pool;
      s.pool_kernel = l.kernel;
      s.pool_stride = l.stride;
      s.out = shapes[i];
    } else if (l.type == LayerType::ReLU) {
      s.kind = ImageStep::Kind::Relu;
      s.out = cur;
    } else {
      throw Error("model '" + model.name + "': layer '" + l.name + "' (" + layer_type_name(l.type) +
                  ") is not supported before the fully connected layers");
    }
    cur = s.out;
    plan->act_scratch = std::max(plan->act_scratch, elems(cur));
    plan->image_steps.push_back(std::move(s));
  }
  plan->image_out = elems(cur);

  // Batch stage.
  int width = static_cast<int>(plan->image_out);
  for (; i < n; ++i) {
    const LayerDesc& l = model.layers[i];
    BatchStep s;
    switch (l.type) {
      case LayerType::FullyConnected:
        s.kind = BatchStep::Kind::FullyConnected;
        s.in = l.in;
        s.out = l.out;
        s.weight = weight_of(weights, l.name + ".weight", {l.out, l.in}, model.name);
        s.bias = weight_of(weights, l.name + ".bias", {l.out}, model.name);
        if (i + 1 < n && model.layers[i + 1].type == LayerType::ReLU) {
          s.relu = true;
          ++i;
        }
        if (plan->ks)
          pack_fc(s, *plan->ks);
        else
          s.ld_out = l.out;
        width = l.out;
        break;
      case LayerType::ReLU:
        s.kind = BatchStep::Kind::Relu;
        break;
      case LayerType::Softmax:
        s.kind = BatchStep::Kind::Softmax;
        break;
      case LayerType::Sigmoid:
        s.kind = BatchStep::Kind::Sigmoid;
        break;
      default:
        throw Error("model '" + model.name + "': layer '" + l.name + "' (" +
                    layer_type_name(l.type) + ") cannot follow a fully connected layer");
    }
    s.out = width;
    plan->batch_steps.push_back(std::move(s));
  }
  return plan;
}

// Row stride and data of the activations a batch step reads.
struct Rows {
  float* data;
  long ld;
  int width;
};

}  // namespace

const char* conv_algo_name(ConvAlgo algo) {
  switch (algo) {
    case ConvAlgo::Auto:
      return "auto";
    case ConvAlgo::Direct:
      return "direct";
    case ConvAlgo::Winograd:
      return "winograd";
  }
  return "?";
}

ConvAlgo conv_algo_from_name(const std::string& name) {
  for (ConvAlgo a : {ConvAlgo::Auto, ConvAlgo::Direct, ConvAlgo::Winograd})
    if (name == conv_algo_name(a)) return a;
  throw Error("convolution algorithm '" + name + "': expected auto, direct or winograd");
}

ConvAlgo conv_algo_from_env() {
  const char* env = std::getenv("DOME_CONV");
  if (!env || !*env) return ConvAlgo::Auto;
  try {
    return conv_algo_from_name(env);
  } catch (const Error& e) {
    throw Error(std::string("DOME_CONV: ") + e.what());
  }
}

Network::Network(const ModelDesc& model, const std::map<std::string, Tensor>& weights,
                 const NetworkOptions& options)
    : plan_(compile(model, weights, options.isa, options.bf16, options.conv)),
      ws_(std::make_unique<Workspace>()),
      pool_(std::make_unique<ThreadPool>(options.threads)) {}

Network::~Network() = default;
Network::Network(Network&&) noexcept = default;

Network::Network(const Network& other)
    : plan_(other.plan_),
      ws_(std::make_unique<Workspace>()),
      pool_(std::make_unique<ThreadPool>(other.threads())) {}

const ModelDesc& Network::model() const { return plan_->model; }
Isa Network::isa() const { return plan_->isa; }
bool Network::bf16() const { return plan_->bf16; }
bool Network::winograd() const { return plan_->wino; }
int Network::threads() const { return pool_->size(); }
void Network::set_threads(int threads) { pool_ = std::make_unique<ThreadPool>(threads); }
Shape Network::input_shape() const { return plan_->model.input; }
int Network::output_size() const { return plan_->outputs; }

void Network::run(const Tensor& input, Tensor& output) {
  const Plan& p = *plan_;
  const Shape& want = p.model.input;
  int batch = 0;
  if (input.rank() == 4 && std::equal(want.begin(), want.end(), input.shape().begin() + 1))
    batch = input.dim(0);
  else if (input.rank() == 3 && input.shape() == want)
    batch = 1;
  else
    throw Error("model '" + p.model.name + "': input has shape " + shape_to_string(input.shape()) +
                ", expected [N, " + std::to_string(want[0]) + ", " + std::to_string(want[1]) +
                ", " + std::to_string(want[2]) + "]");
  if (output.rank() != 2 || output.dim(0) != batch || output.dim(1) != p.outputs)
    output.resize({batch, p.outputs});
  if (batch == 0) return;

  // Workspace: sized once per (larger) batch size and thread count.
  Workspace& ws = *ws_;
  const int nthreads = pool_->size();
  if (static_cast<int>(ws.flat.size()) < nthreads) {
    ws.flat.resize(nthreads);
    ws.act0.resize(nthreads);
    ws.act1.resize(nthreads);
    ws.pairs.resize(nthreads);
    for (int t = 0; t < nthreads; ++t) {
      ws.pairs[t].assign(p.pair_scratch, 0u);
      ws.flat[t].resize({static_cast<int>(std::max<size_t>(p.flat_scratch, 1))});
      ws.act0[t].resize({static_cast<int>(std::max<size_t>(p.act_scratch, 1))});
      ws.act1[t].resize({static_cast<int>(std::max<size_t>(p.act_scratch, 1))});
    }
  }
  if (batch > ws.batch_capacity) {
    ws.stage_out.resize({batch, static_cast<int>(p.image_out)});
    ws.batch_bufs.resize(p.batch_steps.size());
    for (size_t s = 0; s < p.batch_steps.size(); ++s)
      if (p.batch_steps[s].kind == BatchStep::Kind::FullyConnected)
        ws.batch_bufs[s].resize({batch, static_cast<int>(p.batch_steps[s].ld_out)});
    ws.batch_capacity = batch;
  }

  // Per-image stage.
  const size_t in_size = shape_elements(want);
  const simd::KernelSet* ks = p.ks;
  pool_->parallel_for(batch, [&](int img, int thread) {
    const float* src = input.data() + static_cast<size_t>(img) * in_size;
    float* flat = ws.flat[thread].data();
    for (size_t k = 0; k < p.image_steps.size(); ++k) {
      const ImageStep& s = p.image_steps[k];
      float* dst = k + 1 == p.image_steps.size()
                       ? ws.stage_out.item(img)
                       : (k % 2 ? ws.act1[thread].data() : ws.act0[thread].data());
      switch (s.kind) {
        case ImageStep::Kind::Conv: {
          const LayerDesc& l = s.layer;
          if (s.wino) {
            ks->conv_winograd(src, s.wgeom, s.packed.data(), s.bias.data(), flat, dst);
          } else if (s.fast) {
            const simd::ConvGeom& g = s.geom;
            if (s.bf16) {
              uint32_t* pairs = ws.pairs[thread].data();
              simd::to_bf16_pairs(src, g.C, static_cast<long>(g.H) * g.W, pairs);
              simd::conv_flat_bf16(pairs, g, s.packed_bf16.data(), flat);
            } else {
              ks->conv_flat(src, g, s.packed.data(), flat);
            }
            if (s.pool2)
              ks->pool2_bias_act(flat, l.out, g.cstride, g.W, g.OH, g.OW, s.bias.data(), s.relu,
                                 dst);
            else
              ks->bias_act(flat, l.out, g.cstride, g.W, g.OH, g.OW, s.bias.data(), s.relu, dst);
          } else {
            const int OH = (s.in[1] + 2 * l.pad - l.kernel) / l.stride + 1;
            const int OW = (s.in[2] + 2 * l.pad - l.kernel) / l.stride + 1;
            float* conv_out = s.pool2 ? flat : dst;
            ref::conv2d(src, s.in[0], s.in[1], s.in[2], s.weight.data(), s.bias.data(), l.out,
                        l.kernel, l.stride, l.pad, conv_out);
            if (s.relu) ref::relu(conv_out, static_cast<long>(l.out) * OH * OW);
            if (s.pool2) ref::maxpool(flat, l.out, OH, OW, 2, 2, dst);
          }
          break;
        }
        case ImageStep::Kind::Pool:
          ref::maxpool(src, s.in[0], s.in[1], s.in[2], s.pool_kernel, s.pool_stride, dst);
          break;
        case ImageStep::Kind::Relu:
          std::memcpy(dst, src, shape_elements(s.in) * sizeof(float));
          ref::relu(dst, static_cast<long>(shape_elements(s.in)));
          break;
      }
      src = dst;
    }
  });
  if (p.image_steps.empty())
    std::memcpy(ws.stage_out.data(), input.data(),
                static_cast<size_t>(batch) * in_size * sizeof(float));

  // Batch stage.
  Rows cur{ws.stage_out.data(), static_cast<long>(p.image_out), static_cast<int>(p.image_out)};
  for (size_t s = 0; s < p.batch_steps.size(); ++s) {
    const BatchStep& b = p.batch_steps[s];
    switch (b.kind) {
      case BatchStep::Kind::FullyConnected: {
        float* out = ws.batch_bufs[s].data();
        const int row_chunks = (batch + kGemmRowChunk - 1) / kGemmRowChunk;
        if (ks) {
          pool_->parallel_for(b.panels * row_chunks, [&](int task, int) {
            const int panel = task / row_chunks, chunk = task % row_chunks;
            const int m0 = chunk * kGemmRowChunk;
            simd::GemmArgs g{cur.data + m0 * cur.ld,
                             cur.ld,
                             std::min(kGemmRowChunk, batch - m0),
                             b.in,
                             b.packed.data(),
                             b.bias_padded.data(),
                             b.relu,
                             out + m0 * b.ld_out,
                             b.ld_out};
            ks->gemm(g, panel, panel + 1);
          });
        } else {
          pool_->parallel_for(batch, [&](int m, int) {
            float* y = out + m * b.ld_out;
            ref::fully_connected(cur.data + m * cur.ld, 1, b.in, b.weight.data(), b.bias.data(),
                                 b.out, y);
            if (b.relu) ref::relu(y, b.out);
          });
        }
        cur = Rows{out, b.ld_out, b.out};
        break;
      }
      case BatchStep::Kind::Relu:
        for (int m = 0; m < batch; ++m) ref::relu(cur.data + m * cur.ld, cur.width);
        break;
      case BatchStep::Kind::Softmax:
        for (int m = 0; m < batch; ++m) ref::softmax(cur.data + m * cur.ld, 1, cur.width);
        break;
      case BatchStep::Kind::Sigmoid:
        for (int m = 0; m < batch; ++m) ref::sigmoid(cur.data + m * cur.ld, cur.width);
        break;
    }
  }
  for (int m = 0; m < batch; ++m)
    std::memcpy(output.item(m), cur.data + m * cur.ld,
                static_cast<size_t>(p.outputs) * sizeof(float));
}

}  // namespace dome
