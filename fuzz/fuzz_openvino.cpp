// libFuzzer target: the OpenVINO IR importer; input = XML text, NUL, .bin bytes.
#include "dome/weights/import_openvino.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = dome::fuzz::split_at_nul(data, size);  // (xml, bin)
  dome::import::ImportOptions o;
  o.dome_orientations = true;
  dome::fuzz::expect_success_or_error(
      [&] { dome::import::import_openvino_bytes(parts.first, parts.second, o, "fuzz", {}); });
  return 0;
}
