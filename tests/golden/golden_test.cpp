// Every built-in network against PyTorch: tools/make_golden.py builds each
// model in PyTorch with seeded random weights, writes them in Dome's native
// format and records inputs and PyTorch's outputs; Dome loads the file,
// runs the inputs on 1 and 2 threads and must agree.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "dome/engine/network.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

// Float rounding of a chain of L multiply-adds grows at most like L * eps
// relative to the magnitudes involved; PyTorch and Dome sum in different
// orders. kGoldenEpsPerTerm * (total reduction length) * (1 + |output|).
constexpr float kGoldenEpsPerTerm = 1.2e-7f;

long reduction_length(const ModelDesc& m) {
  long total = 0;
  for (const auto& l : m.layers) {
    if (l.type == LayerType::Conv) total += static_cast<long>(l.in) * l.kernel * l.kernel;
    if (l.type == LayerType::FullyConnected) total += l.in;
  }
  return total;
}

std::vector<float> read_floats(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return {};
  std::vector<float> v(static_cast<size_t>(f.tellg()) / sizeof(float));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  return v;
}

class Golden : public testing::TestWithParam<std::string> {};

TEST_P(Golden, MatchesPyTorch) {
  const std::string dir = test::data_dir() + "/golden/";
  const std::string base = dir + GetParam();
  if (!test::file_exists(dir + "manifest.json"))
    GTEST_SKIP() << "no golden fixtures in " << dir << " (needs /usr/bin/python3 with torch)";
  const WeightFile w = WeightFile::read(base + ".dwt");
  const ModelDesc expected = models::by_name(GetParam());
  w.require_model(expected, base + ".dwt");
  const std::vector<float> x = read_floats(base + ".input.f32");
  const std::vector<float> want = read_floats(base + ".output.f32");
  const size_t per_image = shape_elements(expected.input);
  ASSERT_EQ(x.size() % per_image, 0u);
  const int batch = static_cast<int>(x.size() / per_image);
  ASSERT_EQ(want.size(), static_cast<size_t>(batch) * expected.output_size());
  Tensor in({batch, expected.input[0], expected.input[1], expected.input[2]});
  std::copy(x.begin(), x.end(), in.data());

  const float scale = kGoldenEpsPerTerm * reduction_length(expected);
  Tensor first;
  for (int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads, ISA " << isa_name(active_isa()));
    Network net(expected, w.tensors, {threads, active_isa()});
    Tensor out;
    net.run(in, out);
    ASSERT_EQ(out.size(), want.size());
    for (int n = 0; n < batch; ++n) {
      const float* got = out.item(n);
      const float* ref = want.data() + static_cast<size_t>(n) * expected.output_size();
      int argmax_got = 0, argmax_ref = 0;
      for (int o = 0; o < expected.output_size(); ++o) {
        EXPECT_NEAR(got[o], ref[o], scale * (1 + std::fabs(ref[o])))
            << "image " << n << " output " << o;
        if (got[o] > got[argmax_got]) argmax_got = o;
        if (ref[o] > ref[argmax_ref]) argmax_ref = o;
      }
      EXPECT_EQ(argmax_got, argmax_ref) << "image " << n;
    }
    if (threads == 1)
      first = out;
    else
      for (size_t i = 0; i < out.size(); ++i)
        ASSERT_EQ(out[i], first[i]) << "thread count changed a result";
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, Golden, testing::ValuesIn(models::builtin_model_names()),
                         [](const testing::TestParamInfo<std::string>& i) {
                           std::string s = i.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

}  // namespace
}  // namespace dome
