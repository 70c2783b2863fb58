#include "dome/weights/import_gpd.hpp"

#include <cstring>
#include <fstream>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"

namespace dome::import {

namespace {

// GPD's files are headerless float32; each must be exactly the size of its
// tensor in the chosen model.
std::vector<float> floats_of(const std::map<std::string, std::string>& files,
                             const std::string& name, size_t expected, const std::string& where) {
  const std::string& bytes = files.at(name);
  if (bytes.size() != expected * 4)
    throw Error(where + "/" + name + ": " + std::to_string(bytes.size()) + " bytes, model needs " +
                std::to_string(expected) + " float32 values = " + std::to_string(expected * 4) +
                " bytes");
  std::vector<float> v(expected);
  std::memcpy(v.data(), bytes.data(), bytes.size());  // little-endian host (x86-64, ARM)
  return v;
}

// Which Dome model a folder holds when --model is not given: GPD's LeNet is
// the Caffe-trained variant (no ReLU after the convolutions); the input
// channel count follows from conv1's size (20 filters x C x 5 x 5 floats).
std::string infer_model(const std::map<std::string, std::string>& files, const std::string& where) {
  const size_t conv1 = files.at("conv1_weights.bin").size();
  const size_t per_channel = 20 * 5 * 5 * 4;
  if (conv1 == 0 || conv1 % per_channel != 0)
    throw Error(where + "/conv1_weights.bin: " + std::to_string(conv1) +
                " bytes is not 20 x C x 5 x 5 float32 values for any channel count C");
  const size_t channels = conv1 / per_channel;
  if (channels != 15 && channels != 12 && channels != 3 && channels != 4)
    throw Error(where + "/conv1_weights.bin: holds a " + std::to_string(channels) +
                "-channel conv1; Dome's LeNets take 15, 12, 3 or 4 channels");
  return "lenet-" + std::to_string(channels);
}

}  // namespace

const std::vector<std::string>& gpd_file_names() {
  static const std::vector<std::string> names = {
      "conv1_weights.bin", "conv1_biases.bin", "conv2_weights.bin", "conv2_biases.bin",
      "ip1_weights.bin",   "ip1_biases.bin",   "ip2_weights.bin",   "ip2_biases.bin"};
  return names;
}

WeightFile import_gpd(const std::string& dir, const ImportOptions& options) {
  std::map<std::string, std::string> files;
  std::string missing;
  nlohmann::json paths = nlohmann::json::object();
  for (const auto& name : gpd_file_names()) {
    const std::string path = dir + "/" + name;
    if (!std::ifstream(path).good()) {
      missing += (missing.empty() ? "" : ", ") + name;
      continue;
    }
    // The largest GPD tensor is ip1 (7200 x 500 floats = 14.4 MB).
    files[name] = read_file(path, 64u << 20);
    paths[name] = path;
  }
  if (!missing.empty())
    throw Error(dir + ": GPD weight folder lacks " + missing + " (a GPD folder holds " +
                std::to_string(gpd_file_names().size()) +
                " files: conv1/conv2/ip1/ip2 _weights.bin "
                "and _biases.bin)");
  return import_gpd_files(files, options, dir,
                          {{"kind", "gpd"}, {"directory", dir}, {"paths", paths}});
}

WeightFile import_gpd_files(const std::map<std::string, std::string>& files,
                            const ImportOptions& options, const std::string& where,
                            nlohmann::json source) {
  for (const auto& name : gpd_file_names())
    if (!files.count(name)) throw Error(where + ": GPD weight folder lacks " + name);
  const ModelDesc model =
      models::by_name(options.model.empty() ? infer_model(files, where) : options.model);
  if (models::is_proposal_model(model))
    throw Error(where + ": GPD weight folders hold LeNet classifiers only, not '" + model.name +
                "'");
  const std::vector<Shape> shapes = model.layer_output_shapes();

  std::vector<SourceLayer> layers;
  size_t fc_seen = 0;
  Shape prev = model.input;
  for (size_t li = 0; li < model.layers.size(); ++li) {
    const LayerDesc& l = model.layers[li];
    SourceLayer s;
    s.type = l.type;
    s.source_name = l.name;
    s.in = l.in;
    s.out = l.out;
    s.kernel = l.kernel;
    s.stride = l.stride;
    s.pad = l.pad;
    if (l.type == LayerType::Conv) {
      const std::string file = l.name + "_weights.bin";  // conv1 / conv2
      // GPD reads conv weights as [filter][channel][ky][kx]: that is OIHW
      // already, so the values are copied unchanged.
      s.weight = Tensor({l.out, l.in, l.kernel, l.kernel});
      const auto w = floats_of(files, file, s.weight.size(), where);
      std::copy(w.begin(), w.end(), s.weight.data());
      s.bias = Tensor({l.out});
      const auto b = floats_of(files, l.name + "_biases.bin", static_cast<size_t>(l.out), where);
      std::copy(b.begin(), b.end(), s.bias.data());
    } else if (l.type == LayerType::FullyConnected) {
      const std::string base = fc_seen++ == 0 ? "ip1" : "ip2";
      const auto w =
          floats_of(files, base + "_weights.bin", static_cast<size_t>(l.in) * l.out, where);
      s.weight = Tensor({l.out, l.in});
      const size_t outs = static_cast<size_t>(l.out);
      if (prev.size() == 3) {
        // ip1 after the last pooling layer. GPD flattens the pooled C x H x W
        // map position-major, k = (y * W + x) * C + c, and stores the weight
        // matrix input-major (Eigen column-major out x in): w[k * out + i] is
        // the weight from input k to unit i. Dome's fc input is channel-major,
        // k' = c * H * W + y * W + x, and its matrix is OI, so:
        //   canonical[i][c*HW + p] = w[(p * C + c) * out + i],  p = y * W + x.
        const size_t c_n = static_cast<size_t>(prev[0]);
        const size_t hw = static_cast<size_t>(prev[1]) * static_cast<size_t>(prev[2]);
        for (size_t i = 0; i < outs; ++i)
          for (size_t c = 0; c < c_n; ++c)
            for (size_t p = 0; p < hw; ++p)
              s.weight[i * c_n * hw + c * hw + p] = w[(p * c_n + c) * outs + i];
      } else {
        // ip2 (and any fc after a flat input): only the input-major storage
        // differs, canonical[i][k] = w[k * out + i] (a plain transpose).
        const size_t ins = static_cast<size_t>(l.in);
        for (size_t i = 0; i < outs; ++i)
          for (size_t k = 0; k < ins; ++k) s.weight[i * ins + k] = w[k * outs + i];
      }
      s.bias = Tensor({l.out});
      const auto b = floats_of(files, base + "_biases.bin", outs, where);
      std::copy(b.begin(), b.end(), s.bias.data());
    }
    layers.push_back(std::move(s));
    prev = shapes[li];
  }
  if (fc_seen != 2)
    throw Error(where + ": model '" + model.name +
                "' does not have GPD's two fully connected layers");
  source["layout"] =
      "conv OIHW as stored; ip1 position-major input (k = (y*12+x)*50 + c) and input-major "
      "storage, "
      "transposed to Dome's OI channel-major; ip2 input-major, transposed";
  ImportOptions o = options;
  o.model = model.name;
  return assemble(std::move(layers), model.input, o, std::move(source), where);
}

}  // namespace dome::import
