// dome bench: measures every registered suite (networks here; encoders and
// the detector register their own) and prints a table, or with --json one
// object per measurement.
#include <algorithm>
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

// Prints a suite's measurements as an aligned table (columns in order of
// first appearance; the suite name is the heading).
void print_table(const std::vector<nlohmann::json>& rows) {
  // JSON objects keep keys sorted; lead with the columns people read first.
  std::vector<std::string> columns;
  for (const char* key :
       {"model", "encoder", "stage", "scene", "batch", "threads", "isa", "images_per_s",
        "candidates_per_s", "gflops", "peak_gflops", "fraction_of_peak"})
    for (const auto& r : rows)
      if (r.contains(key)) {
        columns.push_back(key);
        break;
      }
  for (const auto& r : rows)
    for (auto it = r.begin(); it != r.end(); ++it)
      if (it.key() != "suite" &&
          std::find(columns.begin(), columns.end(), it.key()) == columns.end())
        columns.push_back(it.key());
  auto cell = [](const nlohmann::json& v) {
    if (v.is_number_float()) {
      char buf[32];
      const double d = v.get<double>();
      std::snprintf(buf, sizeof buf, d >= 100 ? "%.0f" : (d >= 1 ? "%.2f" : "%.3f"), d);
      return std::string(buf);
    }
    if (v.is_string()) return v.get<std::string>();
    return v.is_null() ? std::string("-") : v.dump();
  };
  std::vector<size_t> width(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& r : rows)
      width[c] = std::max(width[c], r.contains(columns[c]) ? cell(r[columns[c]]).size() : 1);
  }
  for (size_t c = 0; c < columns.size(); ++c)
    std::printf("%*s  ", static_cast<int>(width[c]), columns[c].c_str());
  std::printf("\n");
  for (const auto& r : rows) {
    for (size_t c = 0; c < columns.size(); ++c)
      std::printf("%*s  ", static_cast<int>(width[c]),
                  r.contains(columns[c]) ? cell(r[columns[c]]).c_str() : "-");
    std::printf("\n");
  }
  std::fflush(stdout);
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
  std::vector<nlohmann::json> rows;
  const BenchEmit emit = [&](const nlohmann::json& j) {
    if (json)
      std::cout << j.dump() << "\n" << std::flush;
    else {
      rows.push_back(j);
      std::cerr << "." << std::flush;  // progress while a suite runs
    }
  };
  for (const auto& [_, name] : order) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), name) == wanted.end()) continue;
    rows.clear();
    if (!json) std::cerr << name << " ";
    bench_suites()[name].run(options, emit);
    if (!json) {
      std::cerr << "\n";
      std::cout << "== " << name << "\n";
      print_table(rows);
    }
  }
  return kExitOk;
}

Register reg("bench", {"benchmark the networks, the hardware peak and the encoders", kUsage, &run});

}  // namespace
}  // namespace dome::cli
