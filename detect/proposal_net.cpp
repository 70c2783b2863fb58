#include "dome/detect/proposal_net.hpp"

#include <algorithm>
#include <cstring>

#include "dome/detect/free_list.hpp"
#include "dome/detect/window_sum.hpp"
#include "dome/engine/error.hpp"
#include "dome/engine/kernels/reference.hpp"
#include "dome/engine/kernels/simd.hpp"
#include "dome/engine/network.hpp"

namespace dome::detect {

namespace {

// (column axis, row axis) of each view, as in encoders/proposal_maps.hpp.
constexpr int kAxes[3][2] = {{0, 1}, {1, 2}, {0, 2}};
// Samples per tail-network batch: bounds the gathered conv1 outputs (20 x 28
// x 28 floats each) to a few MB; results do not depend on it.
constexpr int kChunk = 128;

// The top-left corner, in padded-map coordinates, of the crop window of `p` in
// view v: its unpadded pixel, computed exactly as ThreeViewMaps::crop does
// (tests check the windows against its crops). False when outside the cube.
bool window_origin(const ProposalEncoderParams& prm, const Eigen::Vector3d& p, int view, int& row,
                   int& col) {
  const double half = prm.cube_extent / 2;
  const int size = prm.map_size();
  const int a = kAxes[view][0], b = kAxes[view][1];
  const double fc = (p[a] - (prm.point_of_interest[a] - half)) / prm.metres_per_pixel;
  const double fr = (p[b] - (prm.point_of_interest[b] - half)) / prm.metres_per_pixel;
  if (!(fc >= 0 && fc < size && fr >= 0 && fr < size)) return false;
  col = static_cast<int>(fc);
  row = static_cast<int>(fr);
  return true;
}

// Per-call buffers of the shared-conv1 path.
struct Scratch {
  Tensor padded[3];  // the whole maps, zero padded by crop/2
  Tensor planes[3];  // conv1 response planes of each view, one per output channel
  Tensor tail_in, out;
  Tensor crops;  // PerCrop mode
};

}  // namespace

struct ProposalNet::Impl {
  ModelDesc model;
  int threads = 0;
  std::unique_ptr<FreeList<Network>> full, tail;
  // Shared conv1.
  bool shared = false, relu = false, pool2 = false;
  int channels = 0, kernel = 0, crop = 0;
  Tensor weight, bias;        // conv1, OIHW and O
  std::vector<float> packed;  // SIMD: per view [group][k*k][Q], zero padded
  int groups = 0, q = 0;
  const simd::KernelSet* ks = nullptr;
  int conv_out = 0;  // conv1 output side per crop (crop - kernel + 1)
  mutable FreeList<Scratch> scratch{[] { return std::make_unique<Scratch>(); }};

  // Where the response plane of (view, channel o) puts output pixel (y, x):
  // planes[view][o * stride + y * ld + x].
  struct Layout {
    int ld;
    long stride;
  };
  Layout planes(const ThreeViewMaps& maps, Scratch& s, ThreadPool& pool) const;
  void gather(const std::vector<int>& rows, const std::vector<int>& cols,
              const std::vector<uint8_t>& flags, int begin, int count, const Scratch& s, Layout lay,
              Tensor& tail_in, ThreadPool& pool) const;
};

ProposalNet::ProposalNet(const WeightFile& w, int threads, bool bf16)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.model = w.model;
  m.threads = threads;
  auto proto =
      std::make_shared<Network>(w.model, w.tensors, NetworkOptions{threads, active_isa(), bf16});
  m.full =
      std::make_unique<FreeList<Network>>([proto] { return std::make_unique<Network>(*proto); });
  const Shape in = w.model.input;
  if (in.size() != 3 || in[0] != 3 || in[1] != in[2])
    throw Error("proposal net '" + w.model.name + "': needs a 3 x c x c input, the model takes " +
                shape_to_string(in));
  m.crop = in[1];
  m.ks = simd::kernel_set(proto->isa());
  // Shared conv1 needs: conv (stride 1, no padding), optional ReLU, optional
  // 2x2/2 max pool, then more layers.
  const auto& L = w.model.layers;
  size_t i = 0;
  if (L.empty() || L[0].type != LayerType::Conv || L[0].stride != 1 || L[0].pad != 0) return;
  ++i;
  if (i < L.size() && L[i].type == LayerType::ReLU) m.relu = true, ++i;
  if (i < L.size() && L[i].type == LayerType::MaxPool) {
    if (L[i].kernel != 2 || L[i].stride != 2) return;
    m.pool2 = true;
    ++i;
  }
  if (i >= L.size()) return;
  ModelDesc tail;
  tail.name = w.model.name + "-after-conv1";
  tail.input = w.model.layer_output_shapes()[i - 1];
  tail.layers.assign(L.begin() + static_cast<long>(i), L.end());
  auto tail_proto =
      std::make_shared<Network>(tail, w.tensors, NetworkOptions{threads, active_isa(), bf16});
  m.tail = std::make_unique<FreeList<Network>>(
      [tail_proto] { return std::make_unique<Network>(*tail_proto); });
  m.shared = true;
  m.channels = L[0].out;
  m.kernel = L[0].kernel;
  m.conv_out = m.crop - m.kernel + 1;
  m.weight = w.tensors.at(L[0].name + ".weight");
  m.bias = w.tensors.at(L[0].name + ".bias");
  if (m.ks) {
    // conv1's weights per view for the engine's flat convolution of a
    // 1-channel image (layout of engine/kernels/simd.hpp).
    const int K = m.kernel, O = m.channels;
    m.q = simd::conv_tile_q(O);
    m.groups = (O + m.q - 1) / m.q;
    m.packed.assign(static_cast<size_t>(3) * m.groups * K * K * m.q, 0.f);
    for (int v = 0; v < 3; ++v)
      for (int o = 0; o < O; ++o)
        for (int t = 0; t < K * K; ++t)
          m.packed[((static_cast<size_t>(v) * m.groups + o / m.q) * K * K + t) * m.q + o % m.q] =
              m.weight[(static_cast<size_t>(o) * 3 + v) * K * K + t];
  }
}

ProposalNet::~ProposalNet() = default;

const ModelDesc& ProposalNet::model() const { return impl_->model; }
Shape ProposalNet::input_shape() const { return impl_->model.input; }
int ProposalNet::outputs() const { return impl_->model.output_size(); }
bool ProposalNet::supports_shared_conv1() const { return impl_->shared; }

ProposalNet::Impl::Layout ProposalNet::Impl::planes(const ThreeViewMaps& maps, Scratch& s,
                                                    ThreadPool& pool) const {
  const int size = maps.params().map_size(), pad = crop / 2, P = size + 2 * pad;
  const int K = kernel, O = channels, OH = P - K + 1;
  for (int v = 0; v < 3; ++v) {
    if (s.padded[v].shape() != Shape{P * P}) s.padded[v].resize({P * P});
    s.padded[v].fill(0.f);
    const std::vector<float> m = maps.map(v);
    for (int r = 0; r < size; ++r)
      std::memcpy(s.padded[v].data() + static_cast<size_t>(r + pad) * P + pad,
                  m.data() + static_cast<size_t>(r) * size, sizeof(float) * size);
  }
  if (ks) {
    // One 1-channel convolution per view with that view's slice of the
    // weights, in the flat layout (rows keep the padded width P); tasks are
    // (view, channel group).
    simd::ConvGeom g{};
    g.C = 1;
    g.H = g.W = P;
    g.K = K;
    g.OH = g.OW = OH;
    g.Q = q;
    g.groups = 1;
    g.nvec = ((OH - 1) * P + OH + ks->lanes - 1) / ks->lanes;
    g.cstride = g.nvec * ks->lanes;
    for (int v = 0; v < 3; ++v) {
      const Shape want = {groups * q * g.cstride};
      if (s.planes[v].shape() != want) s.planes[v].resize(want);
    }
    pool.parallel_for(3 * groups, [&](int task, int) {
      const int v = task / groups, grp = task % groups;
      ks->conv_flat(s.padded[v].data(), g,
                    packed.data() + (static_cast<size_t>(v) * groups + grp) * K * K * q,
                    s.planes[v].data() + static_cast<size_t>(grp) * q * g.cstride);
    });
    return {P, g.cstride};
  }
  const long cs = static_cast<long>(OH) * OH;
  for (int v = 0; v < 3; ++v) {
    const Shape want = {static_cast<int>(O * cs)};
    if (s.planes[v].shape() != want) s.planes[v].resize(want);
  }
  const float zero = 0.f;
  pool.parallel_for(3 * O, [&](int task, int) {
    const int v = task / O, o = task % O;
    ref::conv2d(s.padded[v].data(), 1, P, P,
                weight.data() + (static_cast<size_t>(o) * 3 + v) * K * K, &zero, 1, K, 1, 0,
                s.planes[v].data() + o * cs);
  });
  return {OH, cs};
}

void ProposalNet::Impl::gather(const std::vector<int>& rows, const std::vector<int>& cols,
                               const std::vector<uint8_t>& flags, int begin, int count,
                               const Scratch& s, Layout lay, Tensor& tail_in,
                               ThreadPool& pool) const {
  const int O = channels, C = conv_out, PC = pool2 ? C / 2 : C;
  const long per_sample = static_cast<long>(O) * PC * PC;
  const long cs = lay.stride;
  const int ld = lay.ld;
  // Tasks are output channels, so one channel's three planes stay in cache
  // while all samples read their windows of them.
  pool.parallel_for(O, [&](int o, int) {
    float s1[1024];  // one conv1 output row, crop - kernel + 1 <= 1024
    const float b = bias[static_cast<size_t>(o)];
    for (int k = 0; k < count; ++k) {
      const int n = begin + k;
      float* dst = tail_in.data() + k * per_sample + static_cast<long>(o) * PC * PC;
      if (flags[static_cast<size_t>(n)]) {
        std::fill(dst, dst + static_cast<long>(PC) * PC, 0.f);
        continue;
      }
      const float* w0 =
          s.planes[0].data() + o * cs + static_cast<long>(rows[3 * n]) * ld + cols[3 * n];
      const float* w1 =
          s.planes[1].data() + o * cs + static_cast<long>(rows[3 * n + 1]) * ld + cols[3 * n + 1];
      const float* w2 =
          s.planes[2].data() + o * cs + static_cast<long>(rows[3 * n + 2]) * ld + cols[3 * n + 2];
      if (pool2) {
        window_sum_pool2(w0, w1, w2, ld, C, b, relu, dst);
      } else {
        for (int y = 0; y < C; ++y) {
          const long r = static_cast<long>(y) * ld;
          float* o_row = dst + static_cast<long>(y) * C;
          for (int x = 0; x < C; ++x) s1[x] = w0[r + x] + w1[r + x] + w2[r + x] + b;
          for (int x = 0; x < C; ++x) o_row[x] = relu && !(s1[x] > 0) ? 0.f : s1[x];
        }
      }
    }
  });
}

CropStats ProposalNet::score(const ThreeViewMaps& maps, const std::vector<Eigen::Vector3d>& samples,
                             std::vector<float>& out, ThreadPool& pool, Timings& timings,
                             const ProgressFn& progress, Mode mode) const {
  const Impl& m = *impl_;
  const ProposalEncoderParams& prm = maps.params();
  if (prm.crop_size != m.crop)
    throw Error("proposal net '" + m.model.name + "': takes " + std::to_string(m.crop) +
                "^2 crops, the maps give " + std::to_string(prm.crop_size) + "^2");
  const int n = static_cast<int>(samples.size()), no = outputs();
  out.assign(static_cast<size_t>(n) * static_cast<size_t>(no), 0.f);
  auto scratch = m.scratch.acquire();
  Scratch& s = *scratch;
  CropStats stats;
  stats.samples = samples.size();
  if (n == 0) return stats;

  if (mode == Mode::PerCrop || !m.shared) {
    auto net = m.full->acquire();
    for (int b = 0; b < n; b += kChunk) {
      const int cnt = std::min(kChunk, n - b);
      CropStats cs;
      {
        StageTimer st(timings, "crop", progress);
        const std::vector<Eigen::Vector3d> part(samples.begin() + b, samples.begin() + b + cnt);
        s.crops.resize({cnt, 3, m.crop, m.crop});
        cs = maps.crop(part, s.crops, pool);
      }
      stats.outside += cs.outside;
      stats.flags.insert(stats.flags.end(), cs.flags.begin(), cs.flags.end());
      StageTimer st(timings, "proposal", progress);
      net->run(s.crops, s.out);
      std::copy(s.out.data(), s.out.data() + static_cast<size_t>(cnt) * no,
                out.begin() + static_cast<long>(b) * no);
    }
    return stats;
  }

  Impl::Layout lay{};
  {
    StageTimer st(timings, "conv1_maps", progress);
    lay = m.planes(maps, s, pool);
  }
  std::vector<int> rows(static_cast<size_t>(3) * n), cols(static_cast<size_t>(3) * n);
  stats.flags.assign(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i)
    for (int v = 0; v < 3; ++v)
      if (!samples[static_cast<size_t>(i)].allFinite() ||
          !window_origin(prm, samples[static_cast<size_t>(i)], v, rows[3 * i + v],
                         cols[3 * i + v])) {
        stats.flags[static_cast<size_t>(i)] = 1;
        break;
      }
  for (uint8_t f : stats.flags) stats.outside += f;

  auto net = m.tail->acquire();
  const Shape ts = net->input_shape();
  for (int b = 0; b < n; b += kChunk) {
    const int cnt = std::min(kChunk, n - b);
    {
      StageTimer st(timings, "crop", progress);
      s.tail_in.resize({cnt, ts[0], ts[1], ts[2]});
      m.gather(rows, cols, stats.flags, b, cnt, s, lay, s.tail_in, pool);
    }
    StageTimer st(timings, "proposal", progress);
    net->run(s.tail_in, s.out);
    std::copy(s.out.data(), s.out.data() + static_cast<size_t>(cnt) * no,
              out.begin() + static_cast<long>(b) * no);
  }
  return stats;
}

}  // namespace dome::detect
