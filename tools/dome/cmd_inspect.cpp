// dome inspect: describes a native weight file: the model's layers with their
// output shapes, every tensor (shape, on-disk dtype, CRC-32), the metadata and
// where the weights came from.
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome inspect FILE [--json]\n"
    "  Validates FILE (checksums, shapes) and prints its model, tensors, metadata and source.\n"
    "  --json  print one JSON object instead (the file's header plus the layer output shapes)\n";

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const bool json = p.has("--json");
  const std::vector<std::string> pos = p.positional();
  p.finish();
  if (pos.size() != 1) throw Error(std::string("one FILE is required\n") + kUsage);
  const WeightFile w = WeightFile::read(pos[0]);
  nlohmann::json header = read_weight_header(pos[0]);
  if (json) {
    header["layer_output_shapes"] = w.model.layer_output_shapes();
    std::cout << header.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "file: " << pos[0] << "\n";
  std::cout << "model: " << w.model.summary();
  std::cout << "output: " << shape_to_string(w.model.output_shape()) << ", "
            << w.model.macs_per_image() / 1e6 << " M multiply-adds per image\n";
  std::cout << "tensors:\n";
  for (const auto& t : header.at("tensors")) {
    std::printf("  %-16s %-18s %s  crc32 %08x  %zu bytes\n",
                t.at("name").get<std::string>().c_str(),
                shape_to_string(t.at("shape").get<Shape>()).c_str(),
                t.at("dtype").get<std::string>().c_str(), t.at("crc32").get<uint32_t>(),
                t.at("bytes").get<size_t>());
  }
  std::cout << "trained: " << (w.trained() ? "yes" : "no") << "\n";
  nlohmann::json rest = w.metadata;
  if (rest.contains("source")) {
    std::cout << "source: " << rest["source"].dump(2) << "\n";
    rest.erase("source");
  }
  rest.erase("trained");
  if (!rest.empty()) std::cout << "metadata: " << rest.dump(2) << "\n";
  return kExitOk;
}

Register reg("inspect",
             {"describe a native weight file (model, tensors, checksums, source)", kUsage, &run});

}  // namespace
}  // namespace dome::cli
