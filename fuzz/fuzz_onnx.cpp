// libFuzzer target: the ONNX importer on arbitrary ModelProto bytes.
#include "dome/weights/import_onnx.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dome::import::ImportOptions o;
  o.dome_orientations = true;  // reach the proposal-net path too
  dome::fuzz::expect_success_or_error([&] {
    dome::import::import_onnx_bytes(std::string(reinterpret_cast<const char*>(data), size), o,
                                    "fuzz", {});
  });
  return 0;
}
