// Google Benchmark for the encoders: candidates/s (items_per_second) of each
// grasp-image encoder and of the proposal crops, on 1 and 2 threads, on the
// krylon fixture (skipped when ../shared is absent) and a synthetic scene.
#include <benchmark/benchmark.h>

#include "dome/bench/encoders_workload.hpp"
#include "dome/encoders/grasp_image.hpp"

namespace dome::bench {
namespace {

constexpr int kBatch = 256;

const EncoderWorkload* scene(int which) {
  static const std::unique_ptr<EncoderWorkload> krylon = krylon_workload(kBatch);
  static const std::unique_ptr<EncoderWorkload> synthetic = synthetic_workload(kBatch);
  return which == 0 ? krylon.get() : synthetic.get();
}

void BM_GraspImages(benchmark::State& state) {
  const EncoderWorkload* w = scene(static_cast<int>(state.range(0)));
  if (!w) {
    state.SkipWithError("../shared/fixtures/gpd-krylon absent");
    return;
  }
  const GraspImageEncoder enc(grasp_image_kind_from_channels(static_cast<int>(state.range(1))));
  ThreadPool pool(static_cast<int>(state.range(2)));
  Tensor t({kBatch, enc.channels(), 60, 60});
  for (auto _ : state) enc.encode(*w->cloud, w->frames, t, pool);
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.SetLabel(w->scene);
}

void BM_ProposalCrops(benchmark::State& state) {
  const EncoderWorkload* w = scene(static_cast<int>(state.range(0)));
  if (!w) {
    state.SkipWithError("../shared/fixtures/gpd-krylon absent");
    return;
  }
  const ThreeViewMaps maps(w->proposal, w->points);
  ThreadPool pool(static_cast<int>(state.range(1)));
  const int n = 1024;
  std::vector<Eigen::Vector3d> samples(w->samples.begin(), w->samples.begin() + n);
  Tensor t({n, 3, 60, 60});
  for (auto _ : state) maps.crop(samples, t, pool);
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(w->scene);
}

// Args: scene (0 krylon, 1 synthetic), channels, threads.
BENCHMARK(BM_GraspImages)
    ->ArgsProduct({{0, 1}, {15, 12, 3, 4}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProposalCrops)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dome::bench
