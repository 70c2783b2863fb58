// Dome's shipped weights (weights/shipped/, docs/model-cards/): every file is
// found by name, reads and validates, is marked trained with the training
// metadata a model card quotes, and runs in the engine to finite outputs.
#include "dome/weights/shipped.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/models/orientations.hpp"
#include "dome/weights/load.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome {
namespace {

TEST(ShippedWeights, EveryModelLoadsTrainedWithItsMetadata) {
  for (const std::string& name : shipped_model_names()) {
    SCOPED_TRACE(name);
    const std::string path = shipped_weights_file(name);
    const WeightFile w = WeightFile::read(path);
    EXPECT_EQ(w.model.name, name);
    EXPECT_TRUE(w.trained());
    EXPECT_EQ(w.metadata["source"]["kind"], "dome-train");
    const auto& t = w.metadata["training"];
    EXPECT_EQ(t["dataset_manifest_sha256"].get<std::string>().size(), 64u);
    EXPECT_GT(t["train_images"].get<int>(), 1000);
    EXPECT_TRUE(t["test"].contains("test_instances"));
    EXPECT_TRUE(w.metadata.contains("hand_geometry"));
    EXPECT_TRUE(w.metadata.contains("encoder"));
  }
}

TEST(ShippedWeights, ProposalNetCarriesDomesOrientationTable) {
  const WeightFile w = WeightFile::read(shipped_weights_file("psn-196-relu"));
  const Tensor& t = w.tensors.at(kOrientationTensor);
  const std::vector<float> table = models::quarter_dome_table_flat();
  ASSERT_EQ(t.size(), table.size());
  // Written by the Python exporter: the same construction, equal to float rounding.
  for (size_t i = 0; i < table.size(); ++i) ASSERT_NEAR(t.data()[i], table[i], 1e-6f) << i;
}

TEST(ShippedWeights, RunToFiniteOutputsOnRandomImages) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pixel(0.f, 255.f);
  for (const std::string& name : shipped_model_names()) {
    SCOPED_TRACE(name);
    Network net = load_network(shipped_weights_file(name));
    const Shape in = net.input_shape();
    Tensor x({3, in[0], in[1], in[2]});
    for (size_t i = 0; i < x.size(); ++i) x.data()[i] = pixel(rng);
    Tensor y({3, net.output_size()});
    net.run(x, y);
    for (size_t i = 0; i < y.size(); ++i) ASSERT_TRUE(std::isfinite(y.data()[i])) << i;
  }
}

TEST(ShippedWeights, UnknownOrMissingModelIsAClearError) {
  try {
    shipped_weights_file("lenet-7-relu");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lenet-15-relu"), std::string::npos) << e.what();
  }
  // DOME_WEIGHTS_DIR comes first in the search path.
  setenv("DOME_WEIGHTS_DIR", "/nonexistent-dome-weights", 1);
  const auto dirs = shipped_weights_search_path();
  unsetenv("DOME_WEIGHTS_DIR");
  ASSERT_FALSE(dirs.empty());
  EXPECT_EQ(dirs.front(), "/nonexistent-dome-weights");
}

}  // namespace
}  // namespace dome
