// ONNX round trip: PyTorch builds Dome's networks with seeded random weights
// and exports them at several opsets (tools/make_onnx_fixtures.py); Dome
// imports each file and must reproduce PyTorch's outputs. Hostile and
// unsupported variants must be refused with errors naming the node.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dome/engine/error.hpp"
#include "dome/engine/network.hpp"
#include "dome/weights/import_onnx.hpp"
#include "import_test_util.hpp"

namespace dome {
namespace {

std::string fixture_dir() { return test::data_dir() + "/onnx"; }

// Runs the fixture script unless its output is current; the reason to skip
// when it cannot run.
const std::string& make_fixtures() {
  static const std::string skip = [] {
    if (!test::python_available()) return std::string("no ") + test::kPython;
    const auto probe = test::run(std::string(test::kPython) + " -c 'import torch, onnx'");
    if (probe.status != 0) return std::string("torch / onnx are not importable: ") + probe.output;
    test::make_dir(fixture_dir());
    test::FileLock lock(fixture_dir() + ".lock");
    const std::string script = test::source_dir() + "/tools/make_onnx_fixtures.py";
    if (test::up_to_date(fixture_dir() + "/manifest.json", {script})) return std::string();
    const auto r = test::run(std::string(test::kPython) + " " + test::quote(script) + " " +
                             test::quote(fixture_dir()));
    EXPECT_EQ(r.status, 0) << r.output;
    return std::string();
  }();
  return skip;
}

nlohmann::json manifest() {
  return nlohmann::json::parse(test::slurp(fixture_dir() + "/manifest.json"));
}

TEST(OnnxImport, MatchesPyTorchAtEveryOpset) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const auto cases = manifest()["cases"];
  ASSERT_GE(cases.size(), 10u);
  for (const auto& c : cases) {
    const std::string file = c["file"];
    SCOPED_TRACE(file);
    import::ImportOptions o;
    o.trained = false;
    o.dome_orientations = true;  // the psn cases are made for Dome's table
    const WeightFile w = import::import_onnx(fixture_dir() + "/" + file, o);
    EXPECT_EQ(w.model.name, c["model"].get<std::string>());
    EXPECT_EQ(w.metadata["source"]["kind"], "onnx");
    EXPECT_EQ(w.metadata["source"]["opset"], c["opset"]);
    EXPECT_EQ(w.metadata["source"].contains("dropped_layers"), c["head"] == "softmax");
    const int n = c["batch"], ch = c["channels"], outs = c["outputs"];
    const Tensor x =
        test::read_f32(fixture_dir() + "/" + c["input"].get<std::string>(), {n, ch, 60, 60});
    const Tensor want =
        test::read_f32(fixture_dir() + "/" + c["output"].get<std::string>(), {n, outs});
    const double tol = test::output_tolerance(want);
    for (int threads : {1, 2}) {
      const double worst = test::max_output_error(w.model, w.tensors, x, want, threads);
      EXPECT_LE(worst, tol) << "threads " << threads;
      if (threads == 1)
        std::printf("[ info ] %s: max |dome - torch| %.3g (tolerance %.3g)\n", file.c_str(), worst,
                    tol);
    }
  }
}

TEST(OnnxImport, RefusesHostileAndUnsupportedFiles) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const auto hostile = manifest()["hostile"];
  ASSERT_GE(hostile.size(), 8u);
  for (const auto& h : hostile) {
    const std::string file = h["file"];
    SCOPED_TRACE(file);
    test::expect_refusal([&] { import::import_onnx(fixture_dir() + "/" + file); },
                         test::strings(h["expect"]));
  }
}

TEST(OnnxImport, RefusesTruncatedFilesAndModelMismatch) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const std::string bytes = test::slurp(fixture_dir() + "/lenet15_opset11.onnx");
  for (size_t cut : {size_t{0}, size_t{10}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(import::import_onnx_bytes(bytes.substr(0, cut), {}, "cut", {}), Error) << cut;
  import::ImportOptions o;
  o.model = "lenet-15-relu";  // the file has no ReLU after its convolutions
  test::expect_refusal([&] { import::import_onnx_bytes(bytes, o, "f.onnx", {}); },
                       {"lenet-15-relu"});
  // A proposal net without the user's word on its orientation table.
  test::expect_refusal([&] { import::import_onnx(fixture_dir() + "/psn196_opset13.onnx"); },
                       {"--orientations dome"});
}

TEST(OnnxImport, CliWritesAFileDomeCanRun) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const std::string out = test::data_dir() + "/onnx-cli.dwt";
  const auto r = test::run(test::quote(test::cli()) + " import onnx " +
                           test::quote(fixture_dir() + "/lenet15_opset17.onnx") + " -o " +
                           test::quote(out) + " --model lenet-15 --untrained");
  ASSERT_EQ(r.status, 0) << r.output;
  const WeightFile w = WeightFile::read(out);
  EXPECT_EQ(w.model.name, "lenet-15");
  EXPECT_FALSE(w.trained());
  const auto bad =
      test::run(test::quote(test::cli()) + " import onnx " +
                test::quote(fixture_dir() + "/bad_op.onnx") + " -o " + test::quote(out + ".bad"));
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("AveragePool"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace dome
