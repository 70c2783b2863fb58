#include "dome/weights/weight_file.hpp"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <set>

#include "dome/engine/error.hpp"
#include "dome/models/models.hpp"
#include "dome/models/orientations.hpp"
#include "dome/weights/half.hpp"

namespace dome {

namespace {

constexpr char kMagic[8] = {'D', 'O', 'M', 'E', 'W', 'G', 'T', 'S'};
constexpr uint32_t kByteOrderMark = 0x01020304u;
constexpr size_t kPrefixBytes = 40;
constexpr size_t kDataAlignment = 64;
// Bounds that keep hostile files from costing unbounded memory or time.
constexpr uint64_t kMaxHeaderBytes = 16u << 20;
constexpr uint64_t kMaxFileBytes = 1ull << 30;
constexpr size_t kMaxTensors = 1024;
constexpr size_t kMaxRank = 4;
constexpr float kOrientationTolerance = 1e-6f;

size_t align_up(size_t n) { return (n + kDataAlignment - 1) / kDataAlignment * kDataAlignment; }

template <typename T>
void put(std::string& out, size_t at, T value) {
  std::memcpy(&out[at], &value, sizeof value);  // x86-64 and ARM are little-endian
}

template <typename T>
T get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

DType dtype_from_name(const std::string& s, const std::string& where) {
  if (s == "f32") return DType::F32;
  if (s == "f16") return DType::F16;
  throw Error(where + ": unsupported dtype '" + s + "' (supported: f32, f16)");
}

size_t dtype_size(DType d) { return d == DType::F32 ? 4 : 2; }

}  // namespace

const char* dtype_name(DType dtype) { return dtype == DType::F32 ? "f32" : "f16"; }

uint32_t crc32_of(const void* data, size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    size -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

void WeightFile::validate(const std::string& where) const {
  model.layer_output_shapes();
  std::set<std::string> expected;
  for (const auto& spec : model.tensor_specs()) {
    expected.insert(spec.name);
    auto it = tensors.find(spec.name);
    if (it == tensors.end())
      throw Error(where + ": missing tensor '" + spec.name + "' " + shape_to_string(spec.shape) +
                  " required by model '" + model.name + "'");
    if (it->second.shape() != spec.shape)
      throw Error(where + ": tensor '" + spec.name + "' has shape " +
                  shape_to_string(it->second.shape()) + ", model '" + model.name + "' needs " +
                  shape_to_string(spec.shape));
    for (size_t i = 0; i < it->second.size(); ++i)
      if (!std::isfinite(it->second[i]))
        throw Error(where + ": tensor '" + spec.name + "' holds a non-finite value at index " +
                    std::to_string(i));
  }
  if (models::is_proposal_model(model)) {
    expected.insert(kOrientationTensor);
    auto it = tensors.find(kOrientationTensor);
    if (it == tensors.end())
      throw Error(where + ": proposal model '" + model.name + "' has no '" + kOrientationTensor +
                  "' table; a proposal net's weights are only valid with the table they were "
                  "trained for");
    const std::vector<float> table = models::quarter_dome_table_flat();
    const Shape want = {models::kDomeOrientations, 3, 3};
    if (it->second.shape() != want)
      throw Error(where + ": orientation table has shape " + shape_to_string(it->second.shape()) +
                  ", expected " + shape_to_string(want));
    for (size_t i = 0; i < table.size(); ++i)
      if (!(std::fabs(it->second[i] - table[i]) <= kOrientationTolerance))
        throw Error(where +
                    ": orientation table differs from Dome's quarter-dome table at "
                    "orientation " +
                    std::to_string(i / 9) + "; these weights were made for a different table");
  }
  for (const auto& [name, t] : tensors)
    if (!expected.count(name))
      throw Error(where + ": extra tensor '" + name + "' " + shape_to_string(t.shape()) +
                  " that model '" + model.name + "' does not use");
}

void WeightFile::require_model(const ModelDesc& expected, const std::string& where) const {
  if (model == expected) return;
  std::string msg = where + ": file holds model '" + model.name + "' (input " +
                    shape_to_string(model.input) + ", output " +
                    shape_to_string(model.output_shape()) + ") but '" + expected.name +
                    "' (input " + shape_to_string(expected.input) + ", output " +
                    shape_to_string(expected.output_shape()) + ") was asked for";
  const auto have = model.tensor_specs();
  const auto want = expected.tensor_specs();
  for (size_t i = 0; i < std::min(have.size(), want.size()); ++i)
    if (have[i].shape != want[i].shape || have[i].name != want[i].name) {
      msg += "; first difference: " + have[i].name + " " + shape_to_string(have[i].shape) + " vs " +
             want[i].name + " " + shape_to_string(want[i].shape);
      break;
    }
  throw Error(msg);
}

std::string WeightFile::serialize(DType dtype) const {
  validate("writing weights");
  nlohmann::json header;
  header["format"] = "dome-weights";
  header["model"] = model.to_json();
  header["metadata"] = metadata;
  header["tensors"] = nlohmann::json::array();
  size_t offset = 0;
  std::vector<std::pair<const Tensor*, size_t>> layout;
  for (const auto& [name, t] : tensors) {
    // The orientation table stays f32 on disk: it is checked to 1e-6.
    const DType d = name == kOrientationTensor ? DType::F32 : dtype;
    const size_t bytes = t.size() * dtype_size(d);
    header["tensors"].push_back({{"name", name},
                                 {"shape", t.shape()},
                                 {"dtype", dtype_name(d)},
                                 {"offset", offset},
                                 {"bytes", bytes}});
    layout.push_back({&t, offset});
    offset = align_up(offset + bytes);
  }
  // Tensor data first (CRCs go into the header), then the header itself.
  std::string data(offset, '\0');
  size_t k = 0;
  for (const auto& [t, off] : layout) {
    auto& entry = header["tensors"][k++];
    const bool f16 = entry["dtype"] == "f16";
    uint8_t* dst = reinterpret_cast<uint8_t*>(&data[off]);
    if (f16) {
      for (size_t i = 0; i < t->size(); ++i) {
        const uint16_t h = float_to_half((*t)[i]);
        std::memcpy(dst + 2 * i, &h, 2);
      }
    } else {
      std::memcpy(dst, t->data(), t->size() * 4);
    }
    entry["crc32"] = crc32_of(dst, entry["bytes"].get<size_t>());
  }
  const std::string json = header.dump();
  const size_t data_offset = align_up(kPrefixBytes + json.size());
  std::string out(data_offset, '\0');
  std::memcpy(&out[0], kMagic, 8);
  put<uint32_t>(out, 8, kWeightFormatVersion);
  put<uint32_t>(out, 12, kByteOrderMark);
  put<uint64_t>(out, 16, json.size());
  put<uint64_t>(out, 24, data.size());
  std::memcpy(&out[kPrefixBytes], json.data(), json.size());
  out += data;
  const uint32_t crc = crc32_of(out.data() + kPrefixBytes, out.size() - kPrefixBytes);
  put<uint32_t>(out, 32, crc);
  return out;
}

void WeightFile::write(const std::string& path, DType dtype) const {
  const std::string bytes = serialize(dtype);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(path + ": cannot open for writing");
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw Error(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot rename temporary file into place");
  }
}

WeightFile WeightFile::read(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw Error(path + ": cannot open weight file");
  const std::streamoff size = f.tellg();
  if (size < 0) throw Error(path + ": cannot determine file size");
  if (static_cast<uint64_t>(size) > kMaxFileBytes)
    throw Error(path + ": file of " + std::to_string(size) + " bytes exceeds the 1 GiB limit");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  f.seekg(0);
  if (size > 0 && !f.read(reinterpret_cast<char*>(bytes.data()), size))
    throw Error(path + ": read failed");
  return parse(bytes.data(), bytes.size(), path);
}

WeightFile WeightFile::parse(const uint8_t* bytes, size_t size, const std::string& name) {
  if (size < kPrefixBytes)
    throw Error(name + ": truncated: " + std::to_string(size) +
                " bytes, the fixed header alone is " + std::to_string(kPrefixBytes));
  if (std::memcmp(bytes, kMagic, 8) != 0)
    throw Error(name + ": not a Dome weight file (bad magic)");
  const uint32_t version = get<uint32_t>(bytes + 8);
  const uint32_t bom = get<uint32_t>(bytes + 12);
  if (bom != kByteOrderMark)
    throw Error(name + ": byte-order mark is wrong (file written big-endian or corrupt)");
  if (version != kWeightFormatVersion)
    throw Error(name + ": unknown format version " + std::to_string(version) +
                " (this build reads version " + std::to_string(kWeightFormatVersion) + ")");
  const uint64_t header_bytes = get<uint64_t>(bytes + 16);
  const uint64_t data_bytes = get<uint64_t>(bytes + 24);
  if (header_bytes > kMaxHeaderBytes)
    throw Error(name + ": header length " + std::to_string(header_bytes) + " is absurd");
  const uint64_t data_offset = align_up(kPrefixBytes + header_bytes);
  if (data_bytes > kMaxFileBytes || data_offset + data_bytes != size)
    throw Error(name + ": " + (data_offset + data_bytes > size ? "truncated" : "trailing bytes") +
                ": header says " + std::to_string(data_offset + data_bytes) + " bytes, file has " +
                std::to_string(size));
  const uint32_t crc = crc32_of(bytes + kPrefixBytes, size - kPrefixBytes);
  if (crc != get<uint32_t>(bytes + 32)) throw Error(name + ": checksum mismatch (file is corrupt)");

  WeightFile w;
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes + kPrefixBytes, bytes + kPrefixBytes + header_bytes);
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": header is not valid JSON: " + e.what());
  }
  try {
    if (header.value("format", "") != "dome-weights")
      throw Error(name + ": header format is not 'dome-weights'");
    w.model = ModelDesc::from_json(header.at("model"));
    w.metadata = header.value("metadata", nlohmann::json::object());
    const auto& list = header.at("tensors");
    if (!list.is_array() || list.size() > kMaxTensors) throw Error(name + ": bad tensor table");
    const uint8_t* data = bytes + data_offset;
    for (const auto& e : list) {
      const std::string tname = e.at("name").get<std::string>();
      const std::string where = name + ": tensor '" + tname + "'";
      if (w.tensors.count(tname)) throw Error(where + " appears twice");
      const Shape shape = e.at("shape").get<Shape>();
      if (shape.size() > kMaxRank)
        throw Error(where + ": rank " + std::to_string(shape.size()) + " > 4");
      uint64_t elements = 1;
      for (int d : shape) {
        if (d <= 0) throw Error(where + ": bad dimension " + std::to_string(d));
        elements *= static_cast<uint64_t>(d);
        if (elements > data_bytes)
          throw Error(where + ": shape " + shape_to_string(shape) + " exceeds the data region");
      }
      const DType dtype = dtype_from_name(e.at("dtype").get<std::string>(), where);
      const uint64_t offset = e.at("offset").get<uint64_t>();
      const uint64_t nbytes = e.at("bytes").get<uint64_t>();
      if (nbytes != elements * dtype_size(dtype))
        throw Error(where + ": " + std::to_string(nbytes) + " bytes do not match shape " +
                    shape_to_string(shape));
      if (offset % kDataAlignment != 0) throw Error(where + ": offset not 64-byte aligned");
      if (offset > data_bytes || nbytes > data_bytes - offset)
        throw Error(where + ": lies outside the data region");
      if (crc32_of(data + offset, nbytes) != e.at("crc32").get<uint32_t>())
        throw Error(where + ": checksum mismatch");
      Tensor t(shape);
      if (dtype == DType::F32) {
        std::memcpy(t.data(), data + offset, nbytes);
      } else {
        for (size_t i = 0; i < elements; ++i)
          t[i] = half_to_float(get<uint16_t>(data + offset + 2 * i));
      }
      w.tensors.emplace(tname, std::move(t));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": bad header: " + e.what());
  }
  w.validate(name);
  return w;
}

nlohmann::json read_weight_header(const std::string& path) {
  WeightFile::read(path);  // validates everything, including the size limit
  std::ifstream f(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.size() < kPrefixBytes) throw Error(path + ": changed while being read");
  const uint64_t header_bytes = get<uint64_t>(reinterpret_cast<const uint8_t*>(bytes.data()) + 16);
  if (kPrefixBytes + header_bytes > bytes.size()) throw Error(path + ": changed while being read");
  return nlohmann::json::parse(bytes.begin() + kPrefixBytes,
                               bytes.begin() + kPrefixBytes + header_bytes);
}

WeightFile random_weights(const ModelDesc& model, uint64_t seed) {
  WeightFile w;
  w.model = model;
  std::mt19937_64 rng(seed);
  // Uniform in +-sqrt(3 / fan_in) keeps activations of order one through the
  // layers (unit-variance inputs stay unit-variance), so benchmarks and golden
  // tests see realistic magnitudes. Drawn from raw 64-bit words so every
  // standard library produces the same weights for a seed.
  auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); };
  for (const auto& spec : model.tensor_specs()) {
    Tensor t(spec.shape);
    const size_t fan_in = spec.shape.size() > 1 ? t.size() / static_cast<size_t>(spec.shape[0]) : 1;
    const double a = std::sqrt(3.0 / static_cast<double>(fan_in));
    for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>((2 * uniform() - 1) * a);
    w.tensors.emplace(spec.name, std::move(t));
  }
  if (models::is_proposal_model(model)) {
    Tensor table({models::kDomeOrientations, 3, 3});
    const auto flat = models::quarter_dome_table_flat();
    std::copy(flat.begin(), flat.end(), table.data());
    w.tensors.emplace(kOrientationTensor, std::move(table));
  }
  w.metadata = {
      {"trained", false},
      {"source", {{"kind", "random"}, {"seed", seed}}},
      {"notes", "seeded random weights for benchmarking; not trained, scores mean nothing"}};
  return w;
}

}  // namespace dome
