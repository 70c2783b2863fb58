// libFuzzer target: the Caffe importer; input = prototxt text, NUL, caffemodel bytes.
#include "dome/weights/import_caffe.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = dome::fuzz::split_at_nul(data, size);  // (prototxt, caffemodel)
  dome::import::ImportOptions o;
  o.dome_orientations = true;
  dome::fuzz::expect_success_or_error(
      [&] { dome::import::import_caffe_bytes(parts.first, parts.second, o, "fuzz", {}); });
  return 0;
}
