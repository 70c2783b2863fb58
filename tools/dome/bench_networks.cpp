// The `networks` and `peak` suites of dome bench: images/s and GFLOPS of each
// model at batch 1, 64 and 256 on each thread count, next to the fp32 FMA
// peak measured in the same run, so the fraction of the hardware limit is
// read off one run.
#include <chrono>
#include <random>
#include <thread>

#include "bench_suite.hpp"
#include "dome/engine/kernels/simd.hpp"
#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

// GFLOPS of `threads` threads each running 16 independent FMA chains.
double measure_peak_gflops(int threads) {
  const simd::KernelSet* ks = simd::kernel_set(active_isa());
  if (!ks) return 0;
  const long iterations = 20'000'000;
  double best = 0;
  for (int rep = 0; rep < 3; ++rep) {
    std::vector<std::thread> pool;
    const auto start = std::chrono::steady_clock::now();
    for (int t = 0; t < threads; ++t) pool.emplace_back([&] { ks->fma_peak_loop(iterations); });
    for (auto& th : pool) th.join();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, threads * 2.0 * 16 * ks->lanes * iterations / s / 1e9);
  }
  return best;
}

std::map<int, double>& peaks() {
  static std::map<int, double> p;
  return p;
}

double peak_for(int threads) {
  auto it = peaks().find(threads);
  if (it == peaks().end()) it = peaks().emplace(threads, measure_peak_gflops(threads)).first;
  return it->second;
}

void run_peak(const BenchOptions& options, const BenchEmit& emit) {
  for (int t : options.threads)
    emit({{"suite", "peak"},
          {"threads", t},
          {"isa", isa_name(active_isa())},
          {"peak_gflops", peak_for(t)}});
}

void run_networks(const BenchOptions& options, const BenchEmit& emit) {
  const std::vector<std::string> names = {"lenet-15", "lenet-12", "lenet-3", "lenet-4", "psn-196"};
  const std::vector<int> batches =
      options.quick ? std::vector<int>{1, 64} : std::vector<int>{1, 64, 256};
  for (const auto& name : names) {
    const ModelDesc m = models::by_name(name);
    const WeightFile w = random_weights(m, 1);
    const double flops = 2 * m.macs_per_image();
    for (int threads : options.threads) {
      Network net(m, w.tensors, {threads, active_isa()});
      for (int batch : batches) {
        Tensor in({batch, m.input[0], m.input[1], m.input[2]}), out;
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> d(0.f, 255.f);
        for (size_t i = 0; i < in.size(); ++i) in[i] = d(rng);
        const double s = median_seconds_per_call(options, [&] { net.run(in, out); });
        const double ips = batch / s;
        const double gflops = ips * flops / 1e9;
        const double peak = peak_for(threads);
        emit({{"suite", "networks"},
              {"model", name},
              {"batch", batch},
              {"threads", threads},
              {"isa", isa_name(active_isa())},
              {"images_per_s", ips},
              {"ms_per_batch", s * 1e3},
              {"mflop_per_image", flops / 1e6},
              {"gflops", gflops},
              {"peak_gflops", peak},
              {"fraction_of_peak", peak > 0 ? gflops / peak : 0.0}});
      }
    }
  }
}

RegisterBenchSuite peak_suite("peak", {0, &run_peak});
RegisterBenchSuite network_suite("networks", {10, &run_networks});

}  // namespace
}  // namespace dome::cli
