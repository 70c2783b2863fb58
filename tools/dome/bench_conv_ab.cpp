// The `conv-ab` suite of dome bench: the direct and the Winograd convolution
// in the same run, alternating (direct, winograd, direct, ...) so that load
// from other processes hits both alike. Per model, batch and thread count:
// the median wall time and process CPU time per batch of each, and their
// ratios (direct / winograd: > 1 means Winograd is faster).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "bench_suite.hpp"
#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Sample {
  double wall = 0, cpu = 0;  // per call
};

// Repeats fn for at least min_seconds; the time per call.
Sample time_calls(double min_seconds, Network& net, const Tensor& in, Tensor& out) {
  using clock = std::chrono::steady_clock;
  long calls = 0;
  const auto start = clock::now();
  const double cpu0 = cpu_seconds();
  double elapsed = 0;
  do {
    net.run(in, out);
    ++calls;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed < min_seconds);
  return {elapsed / calls, (cpu_seconds() - cpu0) / calls};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void run_conv_ab(const BenchOptions& options, const BenchEmit& emit) {
  const std::vector<std::string> names = {"lenet-4", "lenet-15", "psn-196"};
  const std::vector<int> batches = options.quick ? std::vector<int>{64} : std::vector<int>{64, 256};
  const int rounds = options.quick ? 3 : std::max(5, 2 * options.repeats + 1);
  for (const auto& name : names) {
    const ModelDesc m = models::by_name(name);
    const WeightFile w = random_weights(m, 1);
    for (int threads : options.threads) {
      Network direct(m, w.tensors, {threads, active_isa(), false, ConvAlgo::Direct});
      Network wino(m, w.tensors, {threads, active_isa(), false, ConvAlgo::Auto});
      for (int batch : batches) {
        Tensor in({batch, m.input[0], m.input[1], m.input[2]}), out;
        std::mt19937 rng(1);
        std::uniform_real_distribution<float> d(0.f, 1.f);
        for (size_t i = 0; i < in.size(); ++i) in[i] = d(rng);
        direct.run(in, out);  // warm-up: workspace, caches
        wino.run(in, out);
        std::vector<double> dw, dc, ww, wc, rw, rc;
        for (int r = 0; r < rounds; ++r) {
          const Sample a = time_calls(options.min_seconds, direct, in, out);
          const Sample b = time_calls(options.min_seconds, wino, in, out);
          dw.push_back(a.wall);
          dc.push_back(a.cpu);
          ww.push_back(b.wall);
          wc.push_back(b.cpu);
          rw.push_back(a.wall / b.wall);  // neighbours in time: a steadier ratio
          rc.push_back(a.cpu / b.cpu);
        }
        emit({{"suite", "conv-ab"},
              {"model", name},
              {"batch", batch},
              {"threads", threads},
              {"isa", isa_name(active_isa())},
              {"winograd_used", wino.winograd()},
              {"direct_images_per_s", batch / median(dw)},
              {"winograd_images_per_s", batch / median(ww)},
              {"direct_cpu_ms_per_batch", 1e3 * median(dc)},
              {"winograd_cpu_ms_per_batch", 1e3 * median(wc)},
              {"speedup_wall_median", median(rw)},
              {"speedup_cpu_median", median(rc)},
              {"rounds", rounds}});
      }
    }
  }
}

RegisterBenchSuite conv_ab_suite("conv-ab", {11, &run_conv_ab});

}  // namespace
}  // namespace dome::cli
