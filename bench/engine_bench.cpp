// Google Benchmark: each layer at the real network shapes (GFLOPS) for every
// ISA, and each network at batch 1, 64 and 256 on 1 and 2 threads (images/s,
// GFLOPS). The selected ISA is in the context.
//   build/dome_bench --benchmark_filter=Layer
//   build/dome_bench --benchmark_filter=Net/lenet-15
#include <benchmark/benchmark.h>

#include <random>

#include "dome/engine/kernels/reference.hpp"
#include "dome/engine/kernels/simd.hpp"
#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome {
namespace {

void fill(std::vector<float>& v, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-1, 1);
  for (auto& x : v) x = d(rng);
}

// Conv C->O, 5x5, on an HxW image, fused bias + 2x2 pool, one image per call.
void ConvLayer(benchmark::State& state, Isa isa, int C, int H, int O) {
  const simd::KernelSet* ks = simd::kernel_set(isa);
  if (!cpu_supports(isa)) return state.SkipWithError("ISA unsupported");
  const int K = 5, W = H, OH = H - K + 1, OW = W - K + 1;
  std::vector<float> in(static_cast<size_t>(C) * H * W + 64), w(static_cast<size_t>(O) * C * K * K),
      b(O);
  fill(in, 1);
  fill(w, 2);
  fill(b, 3);
  std::vector<float> out(static_cast<size_t>(O) * OH * OW),
      pooled(static_cast<size_t>(O) * (OH / 2) * (OW / 2));
  if (!ks) {
    for (auto _ : state) {
      ref::conv2d(in.data(), C, H, W, w.data(), b.data(), O, K, 1, 0, out.data());
      ref::maxpool(out.data(), O, OH, OW, 2, 2, pooled.data());
      benchmark::DoNotOptimize(pooled.data());
    }
  } else {
    simd::ConvGeom g{C, H, W, K, OH, OW, simd::conv_tile_q(O), 0, 0, 0};
    g.groups = (O + g.Q - 1) / g.Q;
    g.nvec = ((OH - 1) * W + OW + ks->lanes - 1) / ks->lanes;
    g.cstride = g.nvec * ks->lanes;
    std::vector<float> packed(static_cast<size_t>(g.groups) * C * K * K * g.Q);
    fill(packed, 4);
    std::vector<float> flat(static_cast<size_t>(g.groups) * g.Q * g.cstride + 64);
    for (auto _ : state) {
      ks->conv_flat(in.data(), g, packed.data(), flat.data());
      ks->pool2_bias_act(flat.data(), O, g.cstride, W, OH, OW, b.data(), false, pooled.data());
      benchmark::DoNotOptimize(pooled.data());
    }
  }
  const double flops = 2.0 * O * OH * OW * C * K * K;
  state.counters["GFLOPS"] =
      benchmark::Counter(flops * 1e-9 * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(isa_name(isa));
}

// Fully connected K->N on a batch of M rows.
void FcLayer(benchmark::State& state, Isa isa, int M, int K, int N) {
  const simd::KernelSet* ks = simd::kernel_set(isa);
  if (!cpu_supports(isa)) return state.SkipWithError("ISA unsupported");
  std::vector<float> x(static_cast<size_t>(M) * K), w(static_cast<size_t>(N) * K), b(N);
  fill(x, 1);
  fill(w, 2);
  fill(b, 3);
  if (!ks) {
    std::vector<float> y(static_cast<size_t>(M) * N);
    for (auto _ : state) {
      ref::fully_connected(x.data(), M, K, w.data(), b.data(), N, y.data());
      benchmark::DoNotOptimize(y.data());
    }
  } else {
    const int panels = (N + ks->gemm_nr - 1) / ks->gemm_nr;
    std::vector<float> packed(static_cast<size_t>(panels) * K * ks->gemm_nr),
        bias(panels * ks->gemm_nr);
    fill(packed, 4);
    const long ldc = static_cast<long>(panels) * ks->gemm_nr;
    std::vector<float> y(static_cast<size_t>(M) * ldc);
    for (auto _ : state) {
      ks->gemm({x.data(), K, M, K, packed.data(), bias.data(), true, y.data(), ldc}, 0, panels);
      benchmark::DoNotOptimize(y.data());
    }
  }
  const double flops = 2.0 * M * K * N;
  state.counters["GFLOPS"] =
      benchmark::Counter(flops * 1e-9 * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(isa_name(isa));
}

void Net(benchmark::State& state, const std::string& name) {
  const int batch = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const ModelDesc m = models::by_name(name);
  const WeightFile w = random_weights(m, 1);
  Network net(m, w.tensors, {threads, active_isa()});
  Tensor in({batch, m.input[0], m.input[1], m.input[2]}), out;
  in.fill(0.5f);
  net.run(in, out);
  for (auto _ : state) net.run(in, out);
  state.counters["images_per_s"] = benchmark::Counter(
      static_cast<double>(batch) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["GFLOPS"] = benchmark::Counter(
      2 * m.macs_per_image() * 1e-9 * batch * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(isa_name(active_isa()));
}

void register_all() {
  benchmark::AddCustomContext("dome_isa", isa_name(active_isa()));
  for (Isa isa : {Isa::Scalar, Isa::Avx2, Isa::Avx512}) {
    const std::string s = isa_name(isa);
    benchmark::RegisterBenchmark(("Layer/conv1_15x60_pool/" + s).c_str(), ConvLayer, isa, 15, 60,
                                 20);
    benchmark::RegisterBenchmark(("Layer/conv1_3x60_pool/" + s).c_str(), ConvLayer, isa, 3, 60, 20);
    benchmark::RegisterBenchmark(("Layer/conv2_20x28_pool/" + s).c_str(), ConvLayer, isa, 20, 28,
                                 50);
    benchmark::RegisterBenchmark(("Layer/fc1_b64/" + s).c_str(), FcLayer, isa, 64, 7200, 500);
    benchmark::RegisterBenchmark(("Layer/fc1_b1/" + s).c_str(), FcLayer, isa, 1, 7200, 500);
    benchmark::RegisterBenchmark(("Layer/fc2_psn_b64/" + s).c_str(), FcLayer, isa, 64, 500, 196);
  }
  for (const char* name : {"lenet-15", "lenet-12", "lenet-3", "lenet-4", "psn-196"})
    benchmark::RegisterBenchmark((std::string("Net/") + name).c_str(), Net, std::string(name))
        ->ArgsProduct({{1, 64, 256}, {1, 2}})
        ->ArgNames({"batch", "threads"})
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
}

const bool registered = (register_all(), true);

}  // namespace
}  // namespace dome
