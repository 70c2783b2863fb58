// Dome's native weight file (format documented in docs/weight-format.md):
// a fixed 40-byte prefix (magic, version, byte-order mark, sizes, CRC-32),
// a JSON header (model layer list, tensor table, free metadata) and a data
// region of 64-byte aligned little-endian tensors in canonical layout
// (conv OIHW, fully connected OI). Reading validates everything and throws
// dome::Error naming the file and the problem.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "dome/engine/model_desc.hpp"
#include "dome/engine/tensor.hpp"

namespace dome {

enum class DType { F32, F16 };
const char* dtype_name(DType dtype);

constexpr uint32_t kWeightFormatVersion = 1;
// Tensor name of the proposal nets' orientation table (196 x 3 x 3).
constexpr const char* kOrientationTensor = "orientations";

struct WeightFile {
  ModelDesc model;
  std::map<std::string, Tensor> tensors;  // float32 in memory, whatever is on disk
  // Free metadata. Conventional keys: "source" (object with "kind": random,
  // gpd, caffe, onnx, openvino, dome-train, and where it came from),
  // "trained" (bool), "training", "encoder", "notes".
  nlohmann::json metadata = nlohmann::json::object();

  static WeightFile read(const std::string& path);
  // Parses an in-memory file; `name` is used in error messages.
  static WeightFile parse(const uint8_t* bytes, size_t size, const std::string& name);

  // Validates, then writes atomically (temporary file + rename).
  void write(const std::string& path, DType dtype = DType::F32) const;
  std::string serialize(DType dtype = DType::F32) const;

  // Every tensor the model needs is present with its canonical shape, no
  // tensor is extra, and a proposal net carries Dome's orientation table.
  void validate(const std::string& where) const;

  // The file's model must equal `expected` (e.g. a 12-channel file given to
  // a 15-channel description); the error shows both.
  void require_model(const ModelDesc& expected, const std::string& where) const;

  bool trained() const { return metadata.value("trained", false); }
};

// The JSON header of a weight file (model, metadata and the on-disk tensor
// table with dtype, offset, bytes and crc32), after the whole file has been
// validated by WeightFile::read. For `dome inspect`.
nlohmann::json read_weight_header(const std::string& path);

// Seeded random weights for benchmarks and tests, marked as untrained.
WeightFile random_weights(const ModelDesc& model, uint64_t seed);

// CRC-32 (zlib polynomial) of a byte range.
uint32_t crc32_of(const void* data, size_t size);

}  // namespace dome
