// Helpers shared by the test binaries.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>

#include "dome/engine/tensor.hpp"

namespace dome::test {

inline std::string shared_dir() { return DOME_SHARED_DIR; }
inline std::string source_dir() { return DOME_SOURCE_DIR; }
inline std::string data_dir() { return DOME_TEST_DATA_DIR; }
inline std::string cli() { return DOME_CLI; }

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// Skips the current test with a message when a ../shared file is absent.
#define DOME_REQUIRE_SHARED(relpath)                                                    \
  do {                                                                                  \
    if (!::dome::test::file_exists(::dome::test::shared_dir() + "/" + (relpath)))       \
      GTEST_SKIP() << "../shared/" << (relpath) << " is absent; skipping (see README)"; \
  } while (0)

inline void fill_uniform(Tensor& t, std::mt19937& rng, float lo = -1.f, float hi = 1.f) {
  std::uniform_real_distribution<float> d(lo, hi);
  for (size_t i = 0; i < t.size(); ++i) t[i] = d(rng);
}

// Seed for randomised tests: fixed, overridable with DOME_TEST_SEED, and
// printed on failure through SCOPED_TRACE by the caller.
inline uint32_t test_seed() {
  const char* env = std::getenv("DOME_TEST_SEED");
  return env ? static_cast<uint32_t>(std::stoul(env)) : 20261213u;
}

}  // namespace dome::test
