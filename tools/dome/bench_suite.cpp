#include "bench_suite.hpp"

#include <algorithm>
#include <chrono>

namespace dome::cli {

std::map<std::string, BenchSuite>& bench_suites() {
  static std::map<std::string, BenchSuite> suites;
  return suites;
}

double median_seconds_per_call(const BenchOptions& options, const std::function<void()>& fn) {
  using clock = std::chrono::steady_clock;
  fn();  // warm-up: first-call allocations, caches, page faults
  std::vector<double> runs;
  for (int r = 0; r < std::max(1, options.repeats); ++r) {
    long calls = 0;
    const auto start = clock::now();
    double elapsed = 0;
    do {
      fn();
      ++calls;
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    } while (elapsed < options.min_seconds);
    runs.push_back(elapsed / static_cast<double>(calls));
  }
  std::sort(runs.begin(), runs.end());
  return runs[runs.size() / 2];
}

}  // namespace dome::cli
