// The native weight file: round trips (f32 and f16), and a clear error naming
// the file and the problem for every kind of bad file.
#include "dome/weights/weight_file.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/half.hpp"
#include "test_util.hpp"

namespace dome {
namespace {

std::string error_of(const std::string& bytes, const std::string& name = "test.dwt") {
  try {
    WeightFile::parse(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Re-seals a modified file: recomputes the whole-file CRC so that a test
// reaches the check behind it.
void reseal(std::string& bytes) {
  const uint32_t crc = crc32_of(bytes.data() + 40, bytes.size() - 40);
  std::memcpy(&bytes[32], &crc, 4);
}

uint64_t header_length(const std::string& bytes) {
  uint64_t n;
  std::memcpy(&n, &bytes[16], 8);
  return n;
}

// Replaces the JSON header by `json` (re-aligning the data region).
std::string with_header(const std::string& bytes, const std::string& json) {
  const uint64_t old_len = header_length(bytes);
  const size_t old_data = (40 + old_len + 63) / 64 * 64;
  std::string out = bytes.substr(0, 40) + json;
  out.resize((40 + json.size() + 63) / 64 * 64, '\0');
  out += bytes.substr(old_data);
  const uint64_t len = json.size();
  std::memcpy(&out[16], &len, 8);
  reseal(out);
  return out;
}

std::string header_json(const std::string& bytes) { return bytes.substr(40, header_length(bytes)); }

TEST(WeightFile, RoundTripsEveryModelExactly) {
  for (const auto& name : models::builtin_model_names()) {
    const WeightFile w = random_weights(models::by_name(name), 42);
    const std::string bytes = w.serialize();
    const WeightFile r =
        WeightFile::parse(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), name);
    EXPECT_EQ(r.model, w.model) << name;
    EXPECT_EQ(r.metadata, w.metadata) << name;
    ASSERT_EQ(r.tensors.size(), w.tensors.size());
    for (const auto& [tn, t] : w.tensors) {
      const Tensor& u = r.tensors.at(tn);
      ASSERT_EQ(u.shape(), t.shape());
      EXPECT_EQ(std::memcmp(u.data(), t.data(), t.size() * 4), 0) << name << " " << tn;
    }
    EXPECT_FALSE(r.trained());
  }
}

TEST(WeightFile, WritesAndReadsFromDiskAndF16HalvesTheSize) {
  const WeightFile w = random_weights(models::lenet(3, true), 5);
  const std::string f32 = test::data_dir() + "/wf_f32.dwt", f16 = test::data_dir() + "/wf_f16.dwt";
  w.write(f32);
  w.write(f16, DType::F16);
  const WeightFile a = WeightFile::read(f32), b = WeightFile::read(f16);
  std::ifstream s32(f32, std::ios::ate | std::ios::binary),
      s16(f16, std::ios::ate | std::ios::binary);
  EXPECT_LT(static_cast<double>(s16.tellg()), 0.55 * static_cast<double>(s32.tellg()));
  const Tensor& t = w.tensors.at("fc1.weight");
  for (size_t i = 0; i < t.size(); i += 997) {
    EXPECT_EQ(a.tensors.at("fc1.weight")[i], t[i]);
    EXPECT_NEAR(b.tensors.at("fc1.weight")[i], t[i], std::fabs(t[i]) * 1e-3 + 1e-7);
  }
}

TEST(WeightFile, HalfConversionRoundsToNearestAndKeepsSpecials) {
  for (float f : {0.f, -0.f, 1.f, -2.5f, 65504.f, 6.1035156e-05f, 5.9604645e-08f, 0.1f, 1000.1f})
    EXPECT_NEAR(half_to_float(float_to_half(f)), f, std::fabs(f) * 1e-3) << f;
  EXPECT_TRUE(std::isinf(half_to_float(float_to_half(1e6f))));
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(NAN))));
  EXPECT_EQ(float_to_half(1.f), 0x3c00);
  EXPECT_EQ(half_to_float(0x3555), 0.333251953125f);
}

class BadFile : public testing::Test {
 protected:
  std::string good = random_weights(models::lenet(3, false), 1).serialize();
};

TEST_F(BadFile, Truncated) {
  EXPECT_NE(error_of(good.substr(0, 20)).find("truncated"), std::string::npos);
  const std::string e = error_of(good.substr(0, good.size() - 100));
  EXPECT_NE(e.find("test.dwt"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
}

TEST_F(BadFile, TrailingBytes) {
  EXPECT_NE(error_of(good + "xx").find("trailing"), std::string::npos);
}

TEST_F(BadFile, BadMagic) {
  std::string b = good;
  b[0] = 'X';
  EXPECT_NE(error_of(b).find("magic"), std::string::npos);
}

TEST_F(BadFile, BadChecksum) {
  std::string b = good;
  b[b.size() - 7] ^= 0x55;
  EXPECT_NE(error_of(b).find("checksum"), std::string::npos);
}

TEST_F(BadFile, UnknownVersion) {
  std::string b = good;
  const uint32_t v = 7;
  std::memcpy(&b[8], &v, 4);
  const std::string e = error_of(b);
  EXPECT_NE(e.find("version 7"), std::string::npos) << e;
}

TEST_F(BadFile, BigEndianByteOrderMark) {
  std::string b = good;
  const uint32_t bom = 0x04030201;
  std::memcpy(&b[12], &bom, 4);
  EXPECT_NE(error_of(b).find("byte-order"), std::string::npos);
}

TEST_F(BadFile, MissingTensor) {
  WeightFile w = random_weights(models::lenet(3, false), 1);
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  auto& list = h["tensors"];
  for (size_t i = 0; i < list.size(); ++i)
    if (list[i]["name"] == "fc1.bias") list.erase(i);
  const std::string e = error_of(with_header(good, h.dump()));
  EXPECT_NE(e.find("missing tensor 'fc1.bias'"), std::string::npos) << e;
}

TEST_F(BadFile, ExtraTensor) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  nlohmann::json extra = h["tensors"][0];
  extra["name"] = "surprise";
  h["tensors"].push_back(extra);
  const std::string e = error_of(with_header(good, h.dump()));
  EXPECT_NE(e.find("extra tensor 'surprise'"), std::string::npos) << e;
}

TEST_F(BadFile, DuplicateTensor) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  h["tensors"].push_back(h["tensors"][0]);
  EXPECT_NE(error_of(with_header(good, h.dump())).find("twice"), std::string::npos);
}

TEST_F(BadFile, WrongShape) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  for (auto& t : h["tensors"])
    if (t["name"] == "conv1.bias") t["shape"] = {10, 2};
  const std::string e = error_of(with_header(good, h.dump()));
  EXPECT_NE(e.find("conv1.bias"), std::string::npos) << e;
  EXPECT_NE(e.find("[10, 2]"), std::string::npos) << e;
}

TEST_F(BadFile, AbsurdDimensions) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  h["tensors"][0]["shape"] = {1000000, 1000000};
  const std::string e = error_of(with_header(good, h.dump()));
  EXPECT_NE(e.find("exceeds"), std::string::npos) << e;
}

TEST_F(BadFile, TensorOutsideTheDataRegion) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  h["tensors"][0]["offset"] = 1ull << 40;
  EXPECT_NE(error_of(with_header(good, h.dump())).find("outside"), std::string::npos);
}

TEST_F(BadFile, HeaderNotJson) {
  EXPECT_NE(error_of(with_header(good, "{nope")).find("JSON"), std::string::npos);
}

TEST_F(BadFile, InconsistentModel) {
  nlohmann::json h = nlohmann::json::parse(header_json(good));
  h["model"]["layers"][4]["in"] = 7000;  // fc1 no longer matches the flattened conv output
  const std::string e = error_of(with_header(good, h.dump()));
  EXPECT_NE(e.find("fc1"), std::string::npos) << e;
  EXPECT_NE(e.find("7200"), std::string::npos) << e;
}

TEST(WeightFile, TwelveChannelFileForFifteenChannelModelNamesBothShapes) {
  const WeightFile w = random_weights(models::lenet(12, false), 1);
  try {
    w.require_model(models::lenet(15, false), "lenet12.dwt");
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("[12, 60, 60]"), std::string::npos) << m;
    EXPECT_NE(m.find("[15, 60, 60]"), std::string::npos) << m;
    EXPECT_NE(m.find("[20, 12, 5, 5]"), std::string::npos) << m;
    EXPECT_NE(m.find("[20, 15, 5, 5]"), std::string::npos) << m;
  }
}

TEST(WeightFile, ProposalNetNeedsDomesOrientationTable) {
  WeightFile w = random_weights(models::psn196(false), 1);
  w.tensors.at(kOrientationTensor)[9 * 17 + 4] += 0.01f;
  EXPECT_THROW(w.serialize(), Error);
  w.tensors.erase(kOrientationTensor);
  try {
    w.serialize();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("orientations"), std::string::npos) << e.what();
  }
}

TEST(WeightFile, NonFiniteWeightsAreRefused) {
  WeightFile w = random_weights(models::lenet(4, false), 1);
  w.tensors.at("fc2.weight")[3] = NAN;
  EXPECT_THROW(w.serialize(), Error);
}

TEST(WeightFile, MissingFileIsNamed) {
  try {
    WeightFile::read("/nonexistent/x.dwt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.dwt"), std::string::npos);
  }
}

}  // namespace
}  // namespace dome
