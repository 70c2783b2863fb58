// libFuzzer target: Dome's native weight-file loader (WeightFile::parse).
#include "dome/weights/weight_file.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dome::fuzz::expect_success_or_error([&] { dome::WeightFile::parse(data, size, "fuzz"); });
  return 0;
}
