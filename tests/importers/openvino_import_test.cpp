// OpenVINO IR: GPD's two real .xml files with a .bin written from known
// weights at exactly the offsets the XML gives (found here with a regular
// expression, independently of the importer's XML parser), then edits of
// those files that must be refused by name.
#include <gtest/gtest.h>

#include <regex>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/import_openvino.hpp"
#include "import_test_util.hpp"

namespace dome {
namespace {

struct Real {
  const char* xml;
  const char* model;
};
const Real kReal[] = {{"single_view_15_channels.xml", "lenet-15"},
                      {"two_views_12_channels_curv_axis.xml", "lenet-12-relu"}};

// Known weights for `model` and a .bin holding them at the XML's offsets:
// the weighted layers appear in the XML in Dome's order (conv1, conv2, fc1,
// fc2), each with <weights offset size/> then <biases offset size/>.
std::string bin_for(const std::string& xml, const WeightFile& w) {
  static const std::regex blob(R"#(<(weights|biases) offset="(\d+)" size="(\d+)"/>)#");
  const char* order[] = {"conv1.weight", "conv1.bias", "conv2.weight", "conv2.bias",
                         "fc1.weight",   "fc1.bias",   "fc2.weight",   "fc2.bias"};
  std::string bin;
  size_t k = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), blob); it != std::sregex_iterator();
       ++it, ++k) {
    EXPECT_LT(k, 8u);
    if (k >= 8) break;
    const size_t offset = std::stoull((*it)[2]), size = std::stoull((*it)[3]);
    const Tensor& t = w.tensors.at(order[k]);
    EXPECT_EQ(size, t.size() * 4) << order[k];
    if (bin.size() < offset + size) bin.resize(offset + size, '\x7f');  // gaps hold garbage
    std::memcpy(&bin[offset], t.data(), std::min(size, t.size() * 4));
  }
  EXPECT_EQ(k, 8u);
  return bin;
}

TEST(OpenvinoImport, RealXmlsWithGeneratedBin) {
  DOME_REQUIRE_SHARED("data/gpd/single_view_15_channels.xml");
  for (const Real& r : kReal) {
    SCOPED_TRACE(r.xml);
    const std::string xml = test::slurp(test::shared_dir() + "/data/gpd/" + r.xml);
    const WeightFile known = random_weights(models::by_name(r.model), 42);
    const std::string bin = bin_for(xml, known);
    const WeightFile w = import::import_openvino_bytes(xml, bin, {}, r.xml, {{"kind", "openvino"}});
    EXPECT_EQ(w.model.name, r.model);
    for (const auto& [name, t] : known.tensors) {
      ASSERT_TRUE(w.tensors.count(name)) << name;
      ASSERT_EQ(w.tensors.at(name).shape(), t.shape()) << name;
      EXPECT_EQ(std::memcmp(w.tensors.at(name).data(), t.data(), t.size() * 4), 0) << name;
    }
    EXPECT_EQ(w.metadata["source"]["ir_version"], std::string(r.xml).find("two") == 0 ? 4 : 2);
  }
}

TEST(OpenvinoImport, CliOnRealXml) {
  DOME_REQUIRE_SHARED("data/gpd/two_views_12_channels_curv_axis.xml");
  const std::string xml_path = test::shared_dir() + "/data/gpd/two_views_12_channels_curv_axis.xml";
  const std::string bin_path = test::data_dir() + "/two_views.bin";
  test::spit(bin_path,
             bin_for(test::slurp(xml_path), random_weights(models::by_name("lenet-12-relu"), 3)));
  const std::string out = test::data_dir() + "/openvino-cli.dwt";
  const auto r = test::run(test::quote(test::cli()) + " import openvino " + test::quote(xml_path) +
                           " " + test::quote(bin_path) + " -o " + test::quote(out));
  ASSERT_EQ(r.status, 0) << r.output;
  const WeightFile w = WeightFile::read(out);
  EXPECT_EQ(w.model.name, "lenet-12-relu");
  EXPECT_EQ(w.metadata["source"]["mo_version"], "1.5.12.49d067a0");
}

// Replaces the first occurrence of `from` (which must exist) in `s`.
std::string edit(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(OpenvinoImport, RefusesUnsupportedAndHostileFiles) {
  DOME_REQUIRE_SHARED("data/gpd/two_views_12_channels_curv_axis.xml");
  const std::string xml =
      test::slurp(test::shared_dir() + "/data/gpd/two_views_12_channels_curv_axis.xml");
  const std::string bin = bin_for(xml, random_weights(models::by_name("lenet-12-relu"), 9));
  struct Case {
    std::string what, xml, bin;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"unknown layer type",
       edit(xml, R"(name="10" precision="FP32" type="ReLU")",
            R"(name="10" precision="FP32" type="Elu")"),
       bin,
       {"'10'", "Elu"}},
      {"grouped conv", edit(xml, R"(group="1")", R"(group="2")"), bin, {"'9'", "grouped"}},
      {"unknown attribute",
       edit(xml, R"(output="20")", R"(output="20" frobnicate="1")"),
       bin,
       {"'9'", "frobnicate"}},
      {"average pooling",
       edit(xml, "pool-method=\"max\"", "pool-method=\"avg\""),
       bin,
       {"'11'", "avg"}},
      {"fp16 precision",
       edit(xml, R"(name="9" precision="FP32")", R"(name="9" precision="FP16")"),
       bin,
       {"'9'", "FP16"}},
      {"truncated bin", xml, bin.substr(0, bin.size() - 5), {"'33'", "beyond the end"}},
      {"wrong blob size",
       edit(xml, R"(<biases offset="24000" size="80"/>)", R"(<biases offset="24000" size="84"/>)"),
       bin,
       {"'9'", "84 bytes"}},
      {"absurd offset",
       edit(xml, R"(<weights offset="0")", R"(<weights offset="99999999999999999999")"),
       bin,
       {"'9'", "out of range"}},
      {"declared shape",
       edit(xml, "<dim>56</dim>", "<dim>57</dim>"),
       bin,
       {"'9'", "declares output"}},
      {"duplicate id",
       edit(xml, R"(<layer id="2")", R"(<layer id="1")"),
       bin,
       {"two layers have id 1"}},
      {"duplicate name",
       edit(xml, R"(name="10")", R"(name="9")"),
       bin,
       {"two layers are named '9'"}},
      {"cycle",
       edit(xml, "</edges>",
            R"(<edge from-layer="10" from-port="3" to-layer="1" to-port="0"/></edges>)"),
       bin,
       {"two inputs"}},
      {"branch",
       edit(xml, "</edges>",
            R"(<edge from-layer="9" from-port="1" to-layer="4" to-port="0"/></edges>)"),
       bin,
       {"feeds two layers"}},
      {"dangling layer",
       edit(xml, R"(<edge from-layer="9" from-port="1" to-layer="10" to-port="0"/>)", ""),
       bin,
       {"'33'", "not on the chain"}},
      {"IR v10", edit(xml, R"(version="4")", R"(version="10")"), bin, {"IR version 10"}},
      {"not XML", xml.substr(0, xml.size() / 2), bin, {"XML"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    test::expect_refusal([&] { import::import_openvino_bytes(c.xml, c.bin, {}, "ir.xml", {}); },
                         c.expect);
  }
  import::ImportOptions o;
  o.model = "lenet-12";  // the file has ReLUs after its convolutions
  EXPECT_THROW(import::import_openvino_bytes(xml, bin, o, "ir.xml", {}), Error);
}

}  // namespace
}  // namespace dome

namespace dome {
namespace {

// An IR of a LeNet written here (no ../shared needed): IR v2 attribute names
// (kernel-x, stride-x, ...) or v4 ones (kernel="5,5", strides, pads_begin),
// optional ReLU after the convolutions, a SoftMax head; blobs packed in
// tensor order. Returns the XML and fills `bin` from `w`.
std::string make_ir(const WeightFile& w, int channels, bool relu, int version, std::string& bin) {
  std::string layers, edges;
  int id = 0;
  auto dims = [](const Shape& s) {
    std::string out = "<dim>1</dim>";
    for (int d : s) out += "<dim>" + std::to_string(d) + "</dim>";
    return out;
  };
  Shape cur = {channels, 60, 60};
  auto add = [&](const std::string& name, const std::string& type, const std::string& data,
                 const Shape& out, const std::vector<std::string>& blobs) {
    std::string l = "<layer id=\"" + std::to_string(id) + "\" name=\"" + name +
                    "\" precision=\"FP32\" type=\"" + type + "\">";
    if (!data.empty()) l += "<data " + data + "/>";
    if (id > 0) l += "<input><port id=\"0\">" + dims(cur) + "</port></input>";
    l += "<output><port id=\"1\">" + dims(out) + "</port></output>";
    if (!blobs.empty()) {
      l += "<blobs>";
      const char* kinds[] = {"weights", "biases"};
      for (size_t k = 0; k < blobs.size(); ++k) {
        const Tensor& t = w.tensors.at(blobs[k]);
        l += std::string("<") + kinds[k] + " offset=\"" + std::to_string(bin.size()) +
             "\" size=\"" + std::to_string(t.size() * 4) + "\"/>";
        bin.append(reinterpret_cast<const char*>(t.data()), t.size() * 4);
      }
      l += "</blobs>";
    }
    layers += l + "</layer>\n";
    if (id > 0)
      edges += "<edge from-layer=\"" + std::to_string(id - 1) + "\" from-port=\"1\" to-layer=\"" +
               std::to_string(id) + "\" to-port=\"0\"/>\n";
    ++id;
    cur = out;
  };
  const bool v2 = version == 2;
  const std::string conv =
      v2 ? "kernel-x=\"5\" kernel-y=\"5\" stride-x=\"1\" stride-y=\"1\" pad-x=\"0\" pad-y=\"0\" "
           "dilation-x=\"1\" dilation-y=\"1\" group=\"1\" stride=\"1,1,1,1\""
         : "kernel=\"5,5\" strides=\"1,1\" pads_begin=\"0,0\" pads_end=\"0,0\" "
           "dilations=\"1,1\" group=\"1\"";
  const std::string pool =
      v2 ? "kernel-x=\"2\" kernel-y=\"2\" stride-x=\"2\" stride-y=\"2\" pad-x=\"0\" pad-y=\"0\" "
           "pool-method=\"max\" rounding_type=\"ceil\""
         : "kernel=\"2,2\" strides=\"2,2\" pads_begin=\"0,0\" pads_end=\"0,0\" "
           "pool-method=\"max\" rounding_type=\"floor\" exclude-pad=\"true\"";
  add("data", "Input", "", cur, {});
  add("conv1", "Convolution", conv + " output=\"20\"", {20, 56, 56},
      {"conv1.weight", "conv1.bias"});
  if (relu) add("relu_c1", "ReLU", "", cur, {});
  add("pool1", "Pooling", pool, {20, 28, 28}, {});
  add("conv2", "Convolution", conv + " output=\"50\"", {50, 24, 24},
      {"conv2.weight", "conv2.bias"});
  if (relu) add("relu_c2", "ReLU", "", cur, {});
  add("pool2", "Pooling", pool, {50, 12, 12}, {});
  if (!v2) add("flatten", "Reshape", "dim=\"-1,7200\"", {7200}, {});
  add("ip1", "FullyConnected", "out-size=\"500\"", {500}, {"fc1.weight", "fc1.bias"});
  add("relu1", "ReLU", v2 ? "negative_slope=\"0.0\"" : "", cur, {});
  add("ip2", "FullyConnected", "out-size=\"2\"", {2}, {"fc2.weight", "fc2.bias"});
  add("prob", "SoftMax", "axis=\"1\"", {2}, {});
  return "<?xml version=\"1.0\" ?>\n<net batch=\"1\" name=\"test\" version=\"" +
         std::to_string(version) + "\">\n<layers>\n" + layers + "</layers>\n<edges>\n" + edges +
         "</edges>\n</net>\n";
}

TEST(OpenvinoImport, GeneratedIrV2AndV4) {
  for (int version : {2, 4})
    for (int channels : {3, 12})
      for (bool relu : {false, true}) {
        const std::string name = "lenet-" + std::to_string(channels) + (relu ? "-relu" : "");
        SCOPED_TRACE(name + " IR v" + std::to_string(version));
        const WeightFile known = random_weights(models::by_name(name), 77 + channels);
        std::string bin;
        const std::string xml = make_ir(known, channels, relu, version, bin);
        const WeightFile w = import::import_openvino_bytes(xml, bin, {}, "gen.xml", {});
        EXPECT_EQ(w.model.name, name);
        ASSERT_EQ(w.metadata["source"]["dropped_layers"][0]["name"], "prob");
        for (const auto& [t, want] : known.tensors)
          EXPECT_EQ(std::memcmp(w.tensors.at(t).data(), want.data(), want.size() * 4), 0) << t;
      }
}

}  // namespace
}  // namespace dome
