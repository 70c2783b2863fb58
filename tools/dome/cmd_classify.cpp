// dome classify: scores GPD-format grasp images offline with a native weight
// file. Input: raw 8-bit images, N x 60 x 60 x C, HWC per image (the layout
// of GPD's cv::Mat data and of ../shared/fixtures/gpd-krylon/*.u8):
// byte ((n * 60 + row) * 60 + col) * C + ch.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "dome/engine/network.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome classify --weights FILE --images RAW.u8 --shape N,60,60,C [--threads N]\n"
    "  Scores N raw 8-bit HWC images (GPD's layout) and prints one JSON object per line:\n"
    "  {\"index\", \"score\" (logit[1] - logit[0]), \"probability\" (softmax of class 1)} for a\n"
    "  classifier, {\"index\", \"probability\": [196 sigmoid outputs]} for a proposal net.\n"
    "  Pixels enter the net as raw 0..255 floats, as GPD's classifier feeds them.\n"
    "  --threads N  worker threads (default: all)\n";

// Images are converted and run in chunks so memory stays bounded for any N.
constexpr int kChunk = 256;

std::vector<int> parse_shape(const std::string& s) {
  std::vector<int> dims;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    long v = -1;
    try {
      v = std::stol(item, &used);
    } catch (const std::exception&) {
    }
    if (used != item.size() || v <= 0 || v > (1 << 30))
      throw Error("--shape: '" + item + "' is not a positive integer (expected N,60,60,C)");
    dims.push_back(static_cast<int>(v));
  }
  if (dims.size() != 4) throw Error("--shape must be N,H,W,C (e.g. 64,60,60,15), got '" + s + "'");
  return dims;
}

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string weights = p.option("--weights");
  const std::string images = p.option("--images");
  const std::string shape_arg = p.option("--shape");
  const std::string threads_arg = p.option("--threads", "0");
  p.finish();
  if (weights.empty() || images.empty() || shape_arg.empty())
    throw Error(std::string("--weights, --images and --shape are required\n") + kUsage);
  const std::vector<int> dims = parse_shape(shape_arg);
  const int n = dims[0], h = dims[1], wd = dims[2], c = dims[3];
  int threads = 0;
  try {
    threads = std::stoi(threads_arg);
  } catch (const std::exception&) {
    throw Error("--threads: '" + threads_arg + "' is not a number");
  }

  const WeightFile w = WeightFile::read(weights);
  const Shape want = w.model.input;  // {C, H, W}
  if (want != Shape{c, h, wd})
    throw Error("--shape " + shape_arg + ": model '" + w.model.name + "' takes images of " +
                std::to_string(want[1]) + " x " + std::to_string(want[2]) + " x " +
                std::to_string(want[0]) + " channels");
  const size_t image_bytes = static_cast<size_t>(h) * wd * c;
  std::ifstream f(images, std::ios::binary | std::ios::ate);
  if (!f) throw Error(images + ": cannot open");
  const uint64_t size = static_cast<uint64_t>(f.tellg());
  if (size != image_bytes * static_cast<uint64_t>(n))
    throw Error(images + ": " + std::to_string(size) + " bytes, but --shape " + shape_arg +
                " means " + std::to_string(image_bytes * static_cast<uint64_t>(n)) + " bytes");
  f.seekg(0);

  NetworkOptions options;
  options.threads = threads;
  Network net(w.model, w.tensors, options);
  const bool classifier = net.output_size() == 2;
  std::vector<uint8_t> raw(image_bytes * kChunk);
  Tensor input, output;
  const size_t plane = static_cast<size_t>(h) * wd;
  for (int first = 0; first < n; first += kChunk) {
    const int count = std::min(kChunk, n - first);
    if (!f.read(reinterpret_cast<char*>(raw.data()),
                static_cast<std::streamsize>(image_bytes * count)))
      throw Error(images + ": read failed");
    input.resize({count, c, h, wd});
    // HWC bytes -> NCHW floats, values unscaled (GPD's imageToArray).
    for (int i = 0; i < count; ++i) {
      const uint8_t* src = raw.data() + image_bytes * i;
      float* dst = input.item(i);
      for (size_t px = 0; px < plane; ++px)
        for (int ch = 0; ch < c; ++ch) dst[ch * plane + px] = static_cast<float>(src[px * c + ch]);
    }
    net.run(input, output);
    for (int i = 0; i < count; ++i) {
      const float* out = output.item(i);
      nlohmann::json line = {{"index", first + i}};
      if (classifier) {
        const double score = static_cast<double>(out[1]) - static_cast<double>(out[0]);
        line["score"] = score;
        line["probability"] = 1.0 / (1.0 + std::exp(-score));  // softmax of class 1
      } else {
        line["probability"] = std::vector<float>(out, out + net.output_size());
      }
      std::cout << line.dump() << "\n";
    }
  }
  return kExitOk;
}

Register reg("classify", {"score raw 8-bit GPD-format images with a weight file", kUsage, &run});

}  // namespace
}  // namespace dome::cli
