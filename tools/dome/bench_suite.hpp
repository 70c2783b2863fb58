// Benchmark suites of `dome bench`. Each suite (networks, encoders, ...) lives
// in its own file and registers itself; `dome bench` runs them in order and
// prints one JSON object per measurement (--json) or a table.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace dome::cli {

struct BenchOptions {
  std::vector<int> threads = {1, 2};
  double min_seconds = 0.3;  // per measurement, after warm-up
  int repeats = 5;           // the median of this many timed runs is reported
  bool quick = false;        // smaller sweep, for smoke tests
};

using BenchEmit = std::function<void(const nlohmann::json&)>;

struct BenchSuite {
  int order;  // suites run in increasing order
  std::function<void(const BenchOptions&, const BenchEmit&)> run;
};

std::map<std::string, BenchSuite>& bench_suites();

struct RegisterBenchSuite {
  RegisterBenchSuite(const std::string& name, BenchSuite suite) {
    bench_suites()[name] = std::move(suite);
  }
};

// Median wall time in seconds of fn(), each timed run repeating fn until
// min_seconds have passed (the time per call is reported).
double median_seconds_per_call(const BenchOptions& options, const std::function<void()>& fn);

}  // namespace dome::cli
