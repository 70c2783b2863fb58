// dome import: converts weights trained elsewhere (GPD's raw folders, Caffe,
// ONNX, OpenVINO IR) into Dome's native weight file, once, offline.
#include <iostream>

#include "command.hpp"
#include "dome/weights/import_caffe.hpp"
#include "dome/weights/import_gpd.hpp"
#include "dome/weights/import_onnx.hpp"
#include "dome/weights/import_openvino.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome import gpd DIR -o OUT [--model NAME]\n"
    "       dome import caffe NET.prototxt WEIGHTS.caffemodel -o OUT [--model NAME]\n"
    "       dome import onnx FILE.onnx -o OUT [--model NAME]\n"
    "       dome import openvino NET.xml NET.bin -o OUT [--model NAME]\n"
    "\n"
    "  Converts weights into Dome's native format, recording where they came from.\n"
    "  gpd       GPD's raw float32 folder (conv1_weights.bin, ... ip2_biases.bin); the\n"
    "            model (lenet-15, lenet-12, lenet-3, lenet-4: GPD's Caffe-trained LeNet,\n"
    "            no ReLU after the convolutions) follows from conv1's size.\n"
    "  caffe     a V2 prototxt (Input/MemoryData, Convolution, Pooling MAX, InnerProduct,\n"
    "            ReLU, Sigmoid, Softmax, Dropout) and its binary caffemodel\n"
    "  onnx      an ONNX model as PyTorch exports Dome's nets (opset 9-17: Conv, MaxPool,\n"
    "            Relu, Flatten/Reshape, Gemm or MatMul+Add, Softmax, Sigmoid)\n"
    "  openvino  OpenVINO IR v2-v7 (blob form, FP32) of the LeNet family, as GPD ships it\n"
    "  --model NAME        the Dome model the weights are for when the source cannot say\n"
    "                      (lenet-15, lenet-15-relu, ..., psn-196); checked against the file\n"
    "  --orientations dome proposal nets only: the weights were trained for Dome's\n"
    "                      quarter-dome orientation table\n"
    "  --fp16              store tensors as float16\n"
    "  --untrained         mark the weights as untrained (tests, benchmarks)\n";

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string out = p.option("-o", p.option("--out"));
  import::ImportOptions options;
  options.model = p.option("--model");
  const std::string orientations = p.option("--orientations");
  if (!orientations.empty() && orientations != "dome")
    throw Error("--orientations takes only 'dome' (Dome's quarter-dome table), not '" +
                orientations + "'");
  options.dome_orientations = orientations == "dome";
  const bool fp16 = p.has("--fp16");
  options.trained = !p.has("--untrained");
  const std::vector<std::string> pos = p.positional();
  p.finish();
  if (pos.empty() || out.empty())
    throw Error(std::string("a source kind and -o are required\n") + kUsage);
  const std::string& kind = pos[0];
  auto need = [&](size_t n) {
    if (pos.size() != n + 1)
      throw Error("'import " + kind + "' takes " + std::to_string(n) + " file argument(s), got " +
                  std::to_string(pos.size() - 1) + "\n" + kUsage);
  };
  WeightFile w;
  if (kind == "gpd") {
    need(1);
    w = import::import_gpd(pos[1], options);
  } else if (kind == "caffe") {
    need(2);
    w = import::import_caffe(pos[1], pos[2], options);
  } else if (kind == "onnx") {
    need(1);
    w = import::import_onnx(pos[1], options);
  } else if (kind == "openvino") {
    need(2);
    w = import::import_openvino(pos[1], pos[2], options);
  } else {
    throw Error("unknown source kind '" + kind + "' (gpd, caffe, onnx, openvino)\n" + kUsage);
  }
  w.write(out, fp16 ? DType::F16 : DType::F32);
  std::cout << "wrote " << out << ": " << w.model.name << " from " << kind << " (" << pos[1]
            << ")\n";
  return kExitOk;
}

Register reg("import",
             {"convert GPD / Caffe / ONNX / OpenVINO weights to a native file", kUsage, &run});

}  // namespace
}  // namespace dome::cli
