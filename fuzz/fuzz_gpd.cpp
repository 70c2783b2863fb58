// libFuzzer target: the GPD folder importer. The input's first byte picks a
// --model (or none); the rest is cut into the eight files at the 16-bit
// lengths that follow it.
#include "dome/models/models.hpp"
#include "dome/weights/import_gpd.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 17) return 0;
  const auto names = dome::models::builtin_model_names();
  dome::import::ImportOptions o;
  if (data[0] < names.size()) o.model = names[data[0]];
  std::map<std::string, std::string> files;
  size_t at = 17;
  for (size_t i = 0; i < dome::import::gpd_file_names().size(); ++i) {
    size_t len = static_cast<size_t>(data[1 + 2 * i]) | static_cast<size_t>(data[2 + 2 * i]) << 8;
    len = std::min(len, size - at);
    files[dome::import::gpd_file_names()[i]] =
        std::string(reinterpret_cast<const char*>(data) + at, len);
    at += len;
  }
  dome::fuzz::expect_success_or_error(
      [&] { dome::import::import_gpd_files(files, o, "fuzz", {}); });
  return 0;
}
