// The user's path: dome import gpd, dome inspect, dome classify on the
// fixture images, and the refusals' exit codes and messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "dome/models/models.hpp"
#include "dome/weights/import_gpd.hpp"
#include "dome/weights/weight_file.hpp"
#include "import_test_util.hpp"

namespace dome {
namespace {

using test::cli;
using test::data_dir;
using test::quote;
using test::shared_dir;

TEST(ImportCli, GpdMissingIp1ExitsWithItsName) {
  DOME_REQUIRE_SHARED("data/gpd/lenet-3channels/conv1_weights.bin");
  const auto r =
      test::run(quote(cli()) + " import gpd " + quote(shared_dir() + "/data/gpd/lenet-3channels") +
                " -o " + quote(data_dir() + "/never.dwt"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("ip1_weights.bin"), std::string::npos) << r.output;
  EXPECT_FALSE(test::file_exists(data_dir() + "/never.dwt"));
}

TEST(ImportCli, InspectDescribesEveryTensor) {
  const std::string path = data_dir() + "/inspect-random.dwt";
  random_weights(models::by_name("lenet-12-relu"), 5).write(path, DType::F16);
  const auto r = test::run(quote(cli()) + " inspect " + quote(path));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* want : {"lenet-12-relu", "relu_conv1", "[50, 12, 12]", "conv1.weight",
                           "[20, 12, 5, 5]", "f16", "crc32", "\"kind\": \"random\"", "trained: no"})
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
  const auto j = test::run(quote(cli()) + " inspect --json " + quote(path));
  ASSERT_EQ(j.status, 0) << j.output;
  const auto header = nlohmann::json::parse(j.output);
  EXPECT_EQ(header["tensors"].size(), 8u);
  // The CRC printed is the one over the bytes on disk.
  const std::string bytes = test::slurp(path);
  // docs/weight-format.md: header length at byte 16, data 64-byte aligned after
  // the 40-byte prefix and the header.
  uint64_t header_bytes = 0;
  std::memcpy(&header_bytes, bytes.data() + 16, 8);
  const size_t data_offset = (40 + header_bytes + 63) / 64 * 64;
  for (const auto& t : header["tensors"]) {
    const std::string name = t["name"];
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
    EXPECT_EQ(
        t["crc32"].get<uint32_t>(),
        crc32_of(bytes.data() + data_offset + t["offset"].get<size_t>(), t["bytes"].get<size_t>()));
    char hex[16];
    std::snprintf(hex, sizeof hex, "%08x", t["crc32"].get<uint32_t>());
    EXPECT_NE(r.output.find(hex), std::string::npos) << hex;
  }
  const auto bad = test::run(quote(cli()) + " inspect " + quote(data_dir() + "/no-such-file"));
  EXPECT_EQ(bad.status, 1);
}

TEST(ImportCli, ClassifyScoresFixtureImages) {
  DOME_REQUIRE_SHARED("fixtures/gpd-krylon/images_3ch.u8");
  if (!test::python_available()) GTEST_SKIP() << "no " << test::kPython;
  // The seeded-ip1 folder GpdImport builds; rebuilt here if absent.
  const std::string dir = data_dir() + "/gpd-cli-3ch";
  test::make_dir(dir);
  for (const auto& name : import::gpd_file_names())
    if (name != "ip1_weights.bin")
      test::spit(dir + "/" + name, test::slurp(shared_dir() + "/data/gpd/lenet-3channels/" + name));
  const auto gen =
      test::run(std::string(test::kPython) +
                " -c \"import random,struct,sys; r=random.Random(3); "
                "open(sys.argv[1],'wb').write(struct.pack('<3600000f',*[r.gauss(0,0.01) "
                "for _ in range(3600000)]))\" " +
                quote(dir + "/ip1_weights.bin"));
  ASSERT_EQ(gen.status, 0) << gen.output;
  const std::string weights = data_dir() + "/gpd-cli-3ch.dwt";
  const auto imp = test::run(quote(cli()) + " import gpd " + quote(dir) + " -o " + quote(weights));
  ASSERT_EQ(imp.status, 0) << imp.output;
  const auto frames =
      nlohmann::json::parse(test::slurp(shared_dir() + "/fixtures/gpd-krylon/frames.json"));
  const auto r = test::run(quote(cli()) + " classify --weights " + quote(weights) + " --images " +
                           quote(shared_dir() + "/fixtures/gpd-krylon/images_3ch.u8") +
                           " --shape 64,60,60,3 --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  double scale = 0;
  for (const auto& c : frames["candidates"])
    scale = std::max(scale, std::fabs(test::json_number(c["score_3ch_random_ip1"])));
  std::istringstream lines(r.output);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_EQ(j["index"].get<int>(), n);
    const double gpd = test::json_number(frames["candidates"][n]["score_3ch_random_ip1"]);
    EXPECT_NEAR(j["score"].get<double>(), gpd, 1e-5 * scale) << "image " << n;
    const double p = j["probability"].get<double>();
    EXPECT_NEAR(p, 1.0 / (1.0 + std::exp(-j["score"].get<double>())), 1e-12);
    ++n;
  }
  EXPECT_EQ(n, 64);
  // A shape that does not match the file or the model is refused.
  const auto bad =
      test::run(quote(cli()) + " classify --weights " + quote(weights) + " --images " +
                quote(shared_dir() + "/fixtures/gpd-krylon/images_3ch.u8") + " --shape 63,60,60,3");
  EXPECT_EQ(bad.status, 1) << bad.output;
  const auto bad2 = test::run(
      quote(cli()) + " classify --weights " + quote(weights) + " --images " +
      quote(shared_dir() + "/fixtures/gpd-krylon/images_15ch.u8") + " --shape 64,60,60,15");
  EXPECT_EQ(bad2.status, 1) << bad2.output;
  EXPECT_NE(bad2.output.find("lenet-3"), std::string::npos) << bad2.output;
}

}  // namespace
}  // namespace dome

namespace dome {
namespace {

// Writes N random HWC images and the NCHW tensor they stand for.
Tensor random_images(const std::string& path, int n, int c, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string raw(static_cast<size_t>(n) * 60 * 60 * c, '\0');
  for (auto& b : raw) b = static_cast<char>(rng() & 0xff);
  test::spit(path, raw);
  return test::images_to_nchw(raw, n, c);
}

Tensor run_direct(const WeightFile& w, const Tensor& x) {
  Network net(w.model, w.tensors);
  Tensor out;
  net.run(x, out);
  return out;
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> v;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) v.push_back(nlohmann::json::parse(line));
  return v;
}

TEST(ClassifyCli, ScoresEqualTheNetworkOnHwcImages) {
  // 300 images: more than one 256-image chunk.
  const std::string images = test::data_dir() + "/classify-4ch.u8";
  const Tensor x = random_images(images, 300, 4, test::test_seed());
  const std::string weights = test::data_dir() + "/classify-4ch.dwt";
  const WeightFile w = random_weights(models::by_name("lenet-4-relu"), 11);
  w.write(weights);
  const Tensor want = run_direct(w, x);
  const auto r = test::run(quote(cli()) + " classify --weights " + quote(weights) + " --images " +
                           quote(images) + " --shape 300,60,60,4 --threads 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto lines = json_lines(r.output);
  ASSERT_EQ(lines.size(), 300u);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(lines[i]["index"], i);
    // Bit-identical whatever the batching: the same float logits.
    EXPECT_EQ(lines[i]["score"].get<double>(),
              static_cast<double>(want.item(i)[1]) - static_cast<double>(want.item(i)[0]));
  }
  const auto bad = test::run(quote(cli()) + " classify --weights " + quote(weights) + " --images " +
                             quote(images) + " --shape 300,60,60");
  EXPECT_EQ(bad.status, 1) << bad.output;
}

TEST(ClassifyCli, ProposalNetPrintsEveryOrientation) {
  const std::string images = test::data_dir() + "/classify-psn.u8";
  const Tensor x = random_images(images, 5, 3, test::test_seed() + 1);
  const std::string weights = test::data_dir() + "/classify-psn.dwt";
  const WeightFile w = random_weights(models::by_name("psn-196"), 12);
  w.write(weights);
  const Tensor want = run_direct(w, x);
  const auto r = test::run(quote(cli()) + " classify --weights " + quote(weights) + " --images " +
                           quote(images) + " --shape 5,60,60,3 --threads 1");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto lines = json_lines(r.output);
  ASSERT_EQ(lines.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(lines[i]["probability"].size(), 196u);
    EXPECT_FALSE(lines[i].contains("score"));
    for (int k = 0; k < 196; k += 39)
      EXPECT_EQ(lines[i]["probability"][k].get<float>(), want.item(i)[k]) << i << " " << k;
  }
}

}  // namespace
}  // namespace dome
