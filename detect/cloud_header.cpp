#include "dome/detect/cloud_header.hpp"

#include <fstream>
#include <sstream>
#include <vector>

#include "dome/engine/error.hpp"

namespace dome::detect {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error("point cloud '" + path + "': " + what);
}

long to_long(const std::string& path, const std::string& key, const std::string& tok) {
  try {
    size_t used = 0;
    const long v = std::stol(tok, &used);
    if (used == tok.size() && v >= 0) return v;
  } catch (const std::exception&) {
  }
  fail(path, key + " value '" + tok + "' is not a non-negative integer");
}

}  // namespace

void check_pcd_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open");
  f.seekg(0, std::ios::end);
  const long file_size = static_cast<long>(f.tellg());
  f.seekg(0);
  std::vector<std::string> fields, sizes, types, counts;
  long width = -1, height = -1, points = -1;
  std::string data;
  std::string line;
  int lines = 0;
  while (data.empty() && std::getline(f, line)) {
    if (++lines > 100) fail(path, "no DATA line in the first 100 header lines (not a PCD file?)");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    std::string key, tok;
    is >> key;
    std::vector<std::string> v;
    while (is >> tok) v.push_back(tok);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS")
      fields = v;
    else if (key == "SIZE")
      sizes = v;
    else if (key == "TYPE")
      types = v;
    else if (key == "COUNT")
      counts = v;
    else if (key == "WIDTH" && v.size() == 1)
      width = to_long(path, key, v[0]);
    else if (key == "HEIGHT" && v.size() == 1)
      height = to_long(path, key, v[0]);
    else if (key == "POINTS" && v.size() == 1)
      points = to_long(path, key, v[0]);
    else if (key == "DATA" && v.size() == 1)
      data = v[0];
    else
      fail(path, "unexpected header line '" + line.substr(0, 60) + "' (not a PCD file?)");
  }
  if (data.empty()) fail(path, "no DATA line (not a PCD file?)");
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size())
    fail(path, "FIELDS, SIZE and TYPE must list the same number of entries");
  if (!counts.empty() && counts.size() != fields.size())
    fail(path, "COUNT must list one entry per field");
  if (width <= 0) fail(path, "WIDTH missing or zero");
  if (height < 0) height = 1;
  if (points < 0) points = width * height;
  if (points <= 0) fail(path, "has no points");
  if (width * height != points) fail(path, "WIDTH x HEIGHT differs from POINTS");
  long point_bytes = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    const long s = to_long(path, "SIZE", sizes[i]);
    const long c = counts.empty() ? 1 : to_long(path, "COUNT", counts[i]);
    if (s != 1 && s != 2 && s != 4 && s != 8) fail(path, "SIZE entries must be 1, 2, 4 or 8");
    if (types[i] != "F" && types[i] != "I" && types[i] != "U")
      fail(path, "TYPE entries must be F, I or U");
    if (c <= 0 || c > 1000000) fail(path, "COUNT entries must be positive");
    point_bytes += s * c;
  }
  const long body = file_size - static_cast<long>(f.tellg());
  if (data == "binary") {
    if (body < point_bytes * points)
      fail(path, "binary data is shorter than POINTS x point size (truncated?)");
  } else if (data == "binary_compressed") {
    if (body < 8) fail(path, "compressed data is truncated");
  } else if (data != "ascii") {
    fail(path, "DATA must be ascii, binary or binary_compressed, not '" + data + "'");
  }
}

void check_ply_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open");
  std::string line;
  if (!std::getline(f, line) || line.substr(0, 3) != "ply") fail(path, "does not start with 'ply'");
  bool format = false, vertex = false, x = false, end = false;
  long vertices = -1;
  std::string current;
  int lines = 0;
  while (!end && std::getline(f, line)) {
    if (++lines > 1000) fail(path, "no end_header in the first 1000 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream is(line);
    std::string key;
    is >> key;
    if (key == "format") {
      std::string fmt;
      is >> fmt;
      if (fmt != "ascii" && fmt != "binary_little_endian" && fmt != "binary_big_endian")
        fail(path, "unknown PLY format '" + fmt + "'");
      format = true;
    } else if (key == "element") {
      std::string name, count;
      is >> name >> count;
      current = name;
      if (name == "vertex") vertex = true, vertices = to_long(path, "element vertex", count);
    } else if (key == "property") {
      std::string type, name;
      is >> type >> name;
      if (current == "vertex" && (name == "x" || type == "x")) x = true;
    } else if (key == "end_header") {
      end = true;
    }
  }
  if (!format) fail(path, "no PLY format line");
  if (!end) fail(path, "no end_header");
  if (!vertex || vertices <= 0) fail(path, "no vertices");
  if (!x) fail(path, "vertices have no x/y/z properties");
}

}  // namespace dome::detect
