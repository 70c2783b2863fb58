// Caffe: .caffemodel files built with Python protobuf from PyTorch nets with
// seeded weights (tools/make_caffe_fixtures.py), with deploy prototxts and
// GPD's real lenet_15_channels.prototxt; Dome's outputs must equal
// PyTorch's. Unsupported and hostile variants must be refused by name.
#include <gtest/gtest.h>

#include "dome/engine/error.hpp"
#include "dome/weights/import_caffe.hpp"
#include "import_test_util.hpp"

namespace dome {
namespace {

std::string fixture_dir() { return test::data_dir() + "/caffe"; }

// Compiles Dome's Caffe schema for Python and runs the fixture script once.
const std::string& make_fixtures() {
  static const std::string skip = [] {
    if (!test::python_available()) return std::string("no ") + test::kPython;
    const auto probe =
        test::run(std::string(test::kPython) + " -c 'import torch, google.protobuf'");
    if (probe.status != 0) return "torch / protobuf are not importable: " + probe.output;
    if (test::run("protoc --version").status != 0) return std::string("protoc is not on PATH");
    test::make_dir(fixture_dir());
    test::FileLock lock(fixture_dir() + ".lock");
    const std::string script = test::source_dir() + "/tools/make_caffe_fixtures.py";
    const std::string proto = test::source_dir() + "/weights/proto/dome_caffe.proto";
    if (test::up_to_date(fixture_dir() + "/manifest.json", {script, proto})) return std::string();
    const std::string pb2 = fixture_dir() + "/pb2";
    test::make_dir(fixture_dir());
    test::make_dir(pb2);
    const auto gen = test::run("protoc --python_out=" + test::quote(pb2) + " -I " +
                               test::quote(test::source_dir() + "/weights/proto") + " " +
                               test::quote(test::source_dir() + "/weights/proto/dome_caffe.proto"));
    EXPECT_EQ(gen.status, 0) << gen.output;
    const auto r =
        test::run(std::string(test::kPython) + " " +
                  test::quote(test::source_dir() + "/tools/make_caffe_fixtures.py") + " " +
                  test::quote(fixture_dir()) + " " + test::quote(pb2) + " " +
                  test::quote(test::shared_dir() + "/data/gpd/lenet_15_channels.prototxt"));
    EXPECT_EQ(r.status, 0) << r.output;
    return std::string();
  }();
  return skip;
}

nlohmann::json manifest() {
  return nlohmann::json::parse(test::slurp(fixture_dir() + "/manifest.json"));
}

std::string stem(const std::string& name) { return fixture_dir() + "/" + name; }

TEST(CaffeImport, MatchesPyTorch) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const auto cases = manifest()["cases"];
  ASSERT_GE(cases.size(), 3u);
  for (const auto& c : cases) {
    const std::string name = c["name"];
    SCOPED_TRACE(name);
    import::ImportOptions o;
    o.trained = false;
    o.dome_orientations = true;
    const WeightFile w =
        import::import_caffe(stem(name) + ".prototxt", stem(name) + ".caffemodel", o);
    EXPECT_EQ(w.model.name, c["model"].get<std::string>());
    EXPECT_EQ(w.metadata["source"]["kind"], "caffe");
    EXPECT_EQ(w.metadata["source"].contains("dropped_layers"), c["softmax_dropped"].get<bool>());
    const int n = c["batch"], ch = c["channels"], outs = c["outputs"];
    const Tensor x = test::read_f32(stem(name) + ".input.f32", {n, ch, 60, 60});
    const Tensor want = test::read_f32(stem(name) + ".output.f32", {n, outs});
    const double tol = test::output_tolerance(want);
    for (int threads : {1, 2}) {
      const double worst = test::max_output_error(w.model, w.tensors, x, want, threads);
      EXPECT_LE(worst, tol) << "threads " << threads;
      if (threads == 1)
        std::printf("[ info ] caffe %s: max |dome - torch| %.3g (tolerance %.3g)\n", name.c_str(),
                    worst, tol);
    }
  }
}

TEST(CaffeImport, GpdPrototxtParses) {
  DOME_REQUIRE_SHARED("data/gpd/lenet_15_channels.prototxt");
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  // GPD's real network definition with weights for it: lenet-15, and the
  // MemoryData layer's label top is not part of the chain.
  const WeightFile w = import::import_caffe(
      test::shared_dir() + "/data/gpd/lenet_15_channels.prototxt", stem("gpd15") + ".caffemodel");
  EXPECT_EQ(w.model.name, "lenet-15");
  EXPECT_EQ(w.metadata["source"]["net_name"], "LeNet");
}

TEST(CaffeImport, RefusesUnsupportedAndHostileFiles) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const auto hostile = manifest()["hostile"];
  ASSERT_GE(hostile.size(), 10u);
  for (const auto& h : hostile) {
    const std::string name = h["name"];
    SCOPED_TRACE(name);
    test::expect_refusal(
        [&] { import::import_caffe(stem(name) + ".prototxt", stem(name) + ".caffemodel"); },
        test::strings(h["expect"]));
  }
  // Truncated caffemodels and a wrong model.
  const std::string text = test::slurp(stem("lenet3relu") + ".prototxt");
  const std::string bytes = test::slurp(stem("lenet3relu") + ".caffemodel");
  for (size_t cut : {size_t{3}, bytes.size() / 3, bytes.size() - 2})
    EXPECT_THROW(import::import_caffe_bytes(text, bytes.substr(0, cut), {}, "cut", {}), Error)
        << cut;
  import::ImportOptions o;
  o.model = "lenet-3";
  test::expect_refusal([&] { import::import_caffe_bytes(text, bytes, o, "net", {}); }, {"relu_c1"});
}

TEST(CaffeImport, Cli) {
  if (!make_fixtures().empty()) GTEST_SKIP() << make_fixtures();
  const std::string out = test::data_dir() + "/caffe-cli.dwt";
  const auto r = test::run(
      test::quote(test::cli()) + " import caffe " + test::quote(stem("lenet12") + ".prototxt") +
      " " + test::quote(stem("lenet12") + ".caffemodel") + " -o " + test::quote(out));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(WeightFile::read(out).model.name, "lenet-12");
  const auto insp = test::run(test::quote(test::cli()) + " inspect " + test::quote(out));
  EXPECT_NE(insp.output.find("\"kind\": \"caffe\""), std::string::npos) << insp.output;
}

}  // namespace
}  // namespace dome
