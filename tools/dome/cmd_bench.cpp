// dome bench: measures every registered suite (networks here; encoders and
// the detector register their own) and prints a table, or with --json one
// object per measurement.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "bench_suite.hpp"
#include "command.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome bench [--json] [--suite NAME[,NAME...]] [--threads 1,2] [--quick]\n"
    "  Benchmarks the networks (each model at batch 1, 64 and 256), the measured fp32\n"
    "  FMA peak and every other registered suite, on the given thread counts\n"
    "  (default: 1 and all cores). --json prints one JSON object per line.\n";

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoi(item));
  return out;
}

void print_row(const nlohmann::json& j) {
  // A readable line per measurement, whatever the suite.
  std::string line;
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string v = it.value().is_number_float() ? "" : it.value().dump();
    if (it.value().is_number_float()) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g", it.value().get<double>());
      v = buf;
    }
    if (!v.empty() && v.front() == '"') v = v.substr(1, v.size() - 2);
    line += it.key() + "=" + v + "  ";
  }
  std::cout << line << "\n" << std::flush;
}

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const bool json = p.has("--json");
  BenchOptions options;
  options.quick = p.has("--quick");
  const std::string threads = p.option("--threads");
  const std::string suites = p.option("--suite");
  p.finish();
  if (!threads.empty()) options.threads = parse_list(threads);
  if (options.quick) {
    options.min_seconds = 0.05;
    options.repeats = 1;
  }
  std::vector<std::string> wanted = suites.empty() ? std::vector<std::string>{} : [&] {
    std::vector<std::string> v;
    std::stringstream ss(suites);
    std::string s;
    while (std::getline(ss, s, ',')) v.push_back(s);
    return v;
  }();
  std::vector<std::pair<int, std::string>> order;
  for (const auto& [name, suite] : bench_suites()) order.push_back({suite.order, name});
  std::sort(order.begin(), order.end());
  for (const auto& w : wanted)
    if (!bench_suites().count(w)) throw Error("unknown bench suite '" + w + "'");
  const BenchEmit emit = [&](const nlohmann::json& j) {
    if (json)
      std::cout << j.dump() << "\n" << std::flush;
    else
      print_row(j);
  };
  for (const auto& [_, name] : order) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), name) == wanted.end()) continue;
    if (!json) std::cout << "== " << name << "\n";
    bench_suites()[name].run(options, emit);
  }
  return kExitOk;
}

Register reg("bench", {"benchmark the networks, the hardware peak and the encoders", kUsage, &run});

}  // namespace
}  // namespace dome::cli
