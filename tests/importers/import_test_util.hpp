// Helpers for the importer tests: files, child processes (the CLI and
// /usr/bin/python3) and the GPD fixture records.
#pragma once

#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dome/engine/network.hpp"
#include "dome/engine/tensor.hpp"
#include "test_util.hpp"

namespace dome::test {

constexpr const char* kPython = "/usr/bin/python3";

inline bool python_available() { return ::access(kPython, X_OK) == 0; }

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline void spit(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline void make_dir(const std::string& path) { ::mkdir(path.c_str(), 0755); }

struct RunResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Runs a shell command, capturing its combined output.
inline RunResult run(const std::string& command) {
  RunResult r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

// N x 60 x 60 x C HWC bytes -> {N, C, 60, 60} floats, values unscaled.
inline Tensor images_to_nchw(const std::string& raw, int n, int c, int hw = 60) {
  Tensor t({n, c, hw, hw});
  const size_t plane = static_cast<size_t>(hw) * hw;
  for (int i = 0; i < n; ++i)
    for (size_t px = 0; px < plane; ++px)
      for (int ch = 0; ch < c; ++ch)
        t.item(i)[ch * plane + px] =
            static_cast<uint8_t>(raw[(static_cast<size_t>(i) * plane + px) * c + ch]);
  return t;
}

// frames.json stores numbers as strings; accept both.
inline double json_number(const nlohmann::json& v) {
  return v.is_string() ? std::stod(v.get<std::string>()) : v.get<double>();
}

}  // namespace dome::test
