// Shared by the fuzz targets: every input must end in success or a
// dome::Error; anything else (a crash, a sanitizer report, another exception
// escaping) is a bug libFuzzer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "dome/engine/error.hpp"

namespace dome::fuzz {

// Splits at the first NUL byte: (text before, bytes after). The text part of
// the two-file formats (prototxt, XML) never contains NUL.
inline std::pair<std::string, std::string> split_at_nul(const uint8_t* data, size_t size) {
  const void* nul = std::memchr(data, 0, size);
  const size_t cut = nul ? static_cast<size_t>(static_cast<const uint8_t*>(nul) - data) : size;
  return {std::string(reinterpret_cast<const char*>(data), cut),
          cut < size ? std::string(reinterpret_cast<const char*>(data) + cut + 1, size - cut - 1)
                     : std::string()};
}

template <typename F>
void expect_success_or_error(F&& f) {
  try {
    f();
  } catch (const dome::Error&) {
    // A refusal with a message: the wanted outcome for bad input.
  }
}

}  // namespace dome::fuzz
