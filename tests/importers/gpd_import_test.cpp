// GPD weight folders: missing and mis-sized files are named; with the
// documented seeded ip1, imported weights reproduce the scores GPD's own
// classifier gave the 64 fixture images (frames.json).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dome/engine/error.hpp"
#include "dome/engine/network.hpp"
#include "dome/weights/import_gpd.hpp"
#include "import_test_util.hpp"

namespace dome {
namespace {

using test::data_dir;
using test::shared_dir;

// Regenerates GPD's fixture ip1 (fixtures/gpd-krylon/README.md: Python
// random.Random(seed).gauss(0, 0.01), 3,600,000 times, packed '<f') next to
// copies of the real conv1, conv2, ip1 bias and ip2 files.
std::string assemble_folder(const std::string& real, int seed) {
  const std::string dir = data_dir() + "/gpd-ip1-seed" + std::to_string(seed);
  test::make_dir(dir);
  for (const auto& name : import::gpd_file_names())
    if (name != "ip1_weights.bin") test::spit(dir + "/" + name, test::slurp(real + "/" + name));
  const std::string ip1 = dir + "/ip1_weights.bin";
  if (test::slurp(ip1).size() != 14400000u) {
    const std::string script = "import random, struct, sys\nr = random.Random(" +
                               std::to_string(seed) +
                               ")\nv = [r.gauss(0, 0.01) for _ in range(3600000)]\n"
                               "open(sys.argv[1], 'wb').write(struct.pack('<3600000f', *v))\n";
    test::spit(dir + "/make_ip1.py", script);
    const auto r = test::run(std::string(test::kPython) + " " + test::quote(dir + "/make_ip1.py") +
                             " " + test::quote(ip1));
    EXPECT_EQ(r.status, 0) << r.output;
  }
  return dir;
}

std::vector<double> fixture_scores(const std::string& key) {
  const auto frames =
      nlohmann::json::parse(test::slurp(shared_dir() + "/fixtures/gpd-krylon/frames.json"));
  std::vector<double> v;
  for (const auto& c : frames.at("candidates")) v.push_back(test::json_number(c.at(key)));
  return v;
}

// Max |dome - gpd| over the fixtures, with the given number of threads.
double worst_error(const WeightFile& w, const Tensor& images, const std::vector<double>& gpd,
                   int threads) {
  NetworkOptions o;
  o.threads = threads;
  Network net(w.model, w.tensors, o);
  Tensor out;
  net.run(images, out);
  EXPECT_EQ(out.dim(0), static_cast<int>(gpd.size()));
  double worst = 0;
  for (size_t i = 0; i < gpd.size(); ++i) {
    const float* logits = out.item(static_cast<int>(i));
    worst = std::max(worst, std::fabs(static_cast<double>(logits[1]) - logits[0] - gpd[i]));
  }
  return worst;
}

void check_reproduces_gpd(const std::string& real_dir, int seed, int channels,
                          const std::string& images_file, const std::string& key) {
  if (!test::python_available())
    GTEST_SKIP() << test::kPython << " is absent; cannot regenerate ip1";
  const std::string dir = assemble_folder(shared_dir() + "/" + real_dir, seed);
  const WeightFile w = import::import_gpd(dir);
  EXPECT_EQ(w.model.name, "lenet-" + std::to_string(channels));
  EXPECT_TRUE(w.trained());
  EXPECT_EQ(w.metadata["source"]["kind"], "gpd");
  const std::vector<double> gpd = fixture_scores(key);
  const Tensor images =
      test::images_to_nchw(test::slurp(shared_dir() + "/fixtures/gpd-krylon/" + images_file),
                           static_cast<int>(gpd.size()), channels);
  // Both forward passes are float32 but sum in different orders, so the
  // scores agree to rounding of the network's output scale (the largest
  // |score|, 1236 for 15 channels, 523 for 3): 1e-5 of it. A transposed ip1
  // or a channel mix-up is off by tens to hundreds.
  double scale = 0;
  for (double g : gpd) scale = std::max(scale, std::fabs(g));
  for (int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const double err = worst_error(w, images, gpd, threads);
    EXPECT_LT(err, 1e-5 * scale);
    std::printf("[ info ] %s: max |dome - gpd| = %.3g (scores up to %.0f), %d thread(s)\n",
                key.c_str(), err, scale, threads);
  }
}

TEST(GpdImport, MissingFileIsNamed) {
  DOME_REQUIRE_SHARED("data/gpd/lenet-15channels/conv1_weights.bin");
  test::expect_refusal([] { import::import_gpd(shared_dir() + "/data/gpd/lenet-15channels"); },
                       {"ip1_weights.bin", "lenet-15channels"});
}

TEST(GpdImport, Reproduces15ChannelScores) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/frames.json");
  check_reproduces_gpd("data/gpd/lenet-15channels", 15, 15, "images_15ch.u8",
                       "score_15ch_random_ip1");
}

TEST(GpdImport, Reproduces3ChannelScores) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/frames.json");
  check_reproduces_gpd("data/gpd/lenet-3channels", 3, 3, "images_3ch.u8", "score_3ch_random_ip1");
}

// In-memory folder of the right sizes for `model`, every value distinct.
std::map<std::string, std::string> synthetic_folder(int channels) {
  const std::map<std::string, size_t> floats = {{"conv1_weights.bin", 20u * channels * 25},
                                                {"conv1_biases.bin", 20},
                                                {"conv2_weights.bin", 25000},
                                                {"conv2_biases.bin", 50},
                                                {"ip1_weights.bin", 3600000},
                                                {"ip1_biases.bin", 500},
                                                {"ip2_weights.bin", 1000},
                                                {"ip2_biases.bin", 2}};
  std::map<std::string, std::string> files;
  for (const auto& [name, n] : floats) {
    std::vector<float> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = static_cast<float>(i % 8191) * 1e-4f;
    files[name].assign(reinterpret_cast<const char*>(v.data()), n * 4);
  }
  return files;
}

float float_at(const std::string& bytes, size_t i) {
  float f;
  std::memcpy(&f, bytes.data() + 4 * i, 4);
  return f;
}

TEST(GpdImport, TransposesFollowGpdLayout) {
  auto files = synthetic_folder(3);
  const WeightFile w = import::import_gpd_files(files, {}, "synthetic", {{"kind", "gpd"}});
  EXPECT_EQ(w.model.name, "lenet-3");
  const Tensor& fc1 = w.tensors.at("fc1.weight");
  // Unit i, channel c, position (y, x): GPD's input index (y*12+x)*50 + c.
  for (int i : {0, 7, 499})
    for (int c : {0, 13, 49})
      for (int p : {0, 25, 143})
        EXPECT_EQ(fc1[static_cast<size_t>(i) * 7200 + c * 144 + p],
                  float_at(files["ip1_weights.bin"], static_cast<size_t>(p * 50 + c) * 500 + i));
  const Tensor& fc2 = w.tensors.at("fc2.weight");
  for (int i : {0, 1})
    for (int k : {0, 3, 499})
      EXPECT_EQ(fc2[static_cast<size_t>(i) * 500 + k],
                float_at(files["ip2_weights.bin"], k * 2 + i));
  EXPECT_EQ(w.tensors.at("conv1.weight")[123], float_at(files["conv1_weights.bin"], 123));
}

TEST(GpdImport, WrongSizesAndModelsAreRefused) {
  auto files = synthetic_folder(15);
  files["ip2_weights.bin"].resize(3996);
  test::expect_refusal([&] { import::import_gpd_files(files, {}, "dir", {}); },
                       {"ip2_weights.bin", "3996 bytes"});
  files = synthetic_folder(15);
  import::ImportOptions o;
  o.model = "lenet-3";
  EXPECT_THROW(import::import_gpd_files(files, o, "dir", {}), Error);
  o.model = "psn-196";
  EXPECT_THROW(import::import_gpd_files(files, o, "dir", {}), Error);
  files["conv1_weights.bin"].resize(20 * 7 * 25 * 4);  // 7 channels
  EXPECT_THROW(import::import_gpd_files(files, {}, "dir", {}), Error);
  files.erase("ip1_biases.bin");
  EXPECT_THROW(import::import_gpd_files(files, {}, "dir", {}), Error);
  // The ReLU variant is accepted when asked for: same tensors.
  files = synthetic_folder(15);
  o.model = "lenet-15-relu";
  EXPECT_EQ(import::import_gpd_files(files, o, "dir", {}).model.name, "lenet-15-relu");
}

}  // namespace
}  // namespace dome
