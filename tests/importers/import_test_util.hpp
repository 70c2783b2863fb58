// Helpers for the importer tests: files, child processes (the CLI and
// /usr/bin/python3) and the GPD fixture records.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dome/engine/error.hpp"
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

// True if `output` exists and is newer than every file in `inputs`: ctest
// runs each test in its own process, so generated fixtures are reused
// instead of regenerated per test.
inline bool up_to_date(const std::string& output, const std::vector<std::string>& inputs) {
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0) return false;
  for (const auto& in : inputs) {
    struct stat st {};
    if (::stat(in.c_str(), &st) != 0 || st.st_mtime >= out.st_mtime) return false;
  }
  return true;
}

// Holds an exclusive lock on `path` for its lifetime: ctest -j runs tests
// of one binary in parallel processes, which must not generate the same
// fixtures at once.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : fd_(::open(path.c_str(), O_CREAT | O_RDWR, 0644)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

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

inline Tensor read_f32(const std::string& path, Shape shape) {
  const std::string bytes = slurp(path);
  Tensor t(shape);
  EXPECT_EQ(bytes.size(), t.size() * 4) << path;
  std::memcpy(t.data(), bytes.data(), std::min(bytes.size(), t.size() * 4));
  return t;
}

// Float32 sums of up to K = 7200 terms in another order than the source
// framework's: errors grow like eps * sqrt(K) relative to the output scale
// (inputs are 0..255 pixels, so logits reach the hundreds).
inline double output_tolerance(const Tensor& want) {
  double scale = 1;
  for (size_t i = 0; i < want.size(); ++i)
    scale = std::max(scale, std::fabs(static_cast<double>(want[i])));
  return 8 * std::numeric_limits<float>::epsilon() * std::sqrt(7200.0) * scale;
}

// Max |Dome - want| running `weights` on `x` with the given thread count.
inline double max_output_error(const ModelDesc& model, const std::map<std::string, Tensor>& weights,
                               const Tensor& x, const Tensor& want, int threads) {
  NetworkOptions o;
  o.threads = threads;
  Network net(model, weights, o);
  Tensor got;
  net.run(x, got);
  EXPECT_EQ(got.shape(), want.shape());
  if (got.shape() != want.shape()) return INFINITY;
  double worst = 0;
  for (size_t i = 0; i < want.size(); ++i)
    worst = std::max(worst, std::fabs(static_cast<double>(got[i]) - want[i]));
  return worst;
}

// Calls f, which must throw dome::Error whose message contains every word.
template <typename F>
void expect_refusal(F&& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    for (const auto& w : words)
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos)
          << "'" << w << "' missing from: " << e.what();
  }
}

inline std::vector<std::string> strings(const nlohmann::json& list) {
  return list.get<std::vector<std::string>>();
}

}  // namespace dome::test
