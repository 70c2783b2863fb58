// A network trained by tools/training/train.py (run by the training_selftest
// fixture) and exported to Dome's format gives, in Dome, the outputs PyTorch
// gave for the exported weights on raw 0..255 input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "dome/weights/load.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

std::vector<float> floats(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  std::vector<float> v(f ? static_cast<size_t>(f.tellg()) / 4 : 0);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
  return v;
}

TEST(TrainedExport, DomeReproducesTheExportedNet) {
  const std::string base = test::data_dir() + "/training/lenet-3-relu";
  if (!test::file_exists(base + ".output.f32"))
    GTEST_SKIP() << "no training self-test output (needs /usr/bin/python3 with torch)";
  const WeightFile w = WeightFile::read(base + ".dwt");
  EXPECT_TRUE(w.trained());
  EXPECT_EQ(w.metadata["source"]["kind"], "dome-train");
  Network net(w.model, w.tensors, {2, active_isa()});
  const std::vector<float> x = floats(base + ".input.f32"), want = floats(base + ".output.f32");
  const int batch = static_cast<int>(x.size() / (3 * 60 * 60));
  Tensor in({batch, 3, 60, 60}), out;
  std::copy(x.begin(), x.end(), in.data());
  net.run(in, out);
  ASSERT_EQ(out.size(), want.size());
  float scale = 1;
  for (float v : want) scale = std::max(scale, std::fabs(v));
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(out[i], want[i], 1e-3f * scale) << i;
}

}  // namespace
}  // namespace dome
