// dome random-weights: seeded random weights for benchmarking, marked untrained.
#include <iostream>

#include "command.hpp"
#include "dome/models/models.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome::cli {
namespace {

const char* kUsage =
    "usage: dome random-weights --model NAME [--seed N] [--fp16] -o OUT\n"
    "  Writes seeded random weights for MODEL (lenet-15, lenet-15-relu, ..., psn-196) in\n"
    "  Dome's native format, marked as untrained. For benchmarks and tests only.\n";

int run(const Args& args) {
  ArgParser p(args, kUsage);
  const std::string model = p.option("--model");
  const std::string out = p.option("-o", p.option("--out"));
  const uint64_t seed = std::stoull(p.option("--seed", "1"));
  const bool fp16 = p.has("--fp16");
  p.finish();
  if (model.empty() || out.empty())
    throw Error(std::string("--model and -o are required\n") + kUsage);
  WeightFile w = random_weights(models::by_name(model), seed);
  w.write(out, fp16 ? DType::F16 : DType::F32);
  std::cout << "wrote " << out << ": " << model << ", seed " << seed << ", untrained\n";
  return kExitOk;
}

Register reg("random-weights",
             {"write seeded random (untrained) weights for a model", kUsage, &run});

}  // namespace
}  // namespace dome::cli
