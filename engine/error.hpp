// Errors Dome reports. Every failure a user can cause (bad file, bad shape,
// bad argument) is a dome::Error whose message names the problem; internal
// invariants use assert.
#pragma once

#include <stdexcept>
#include <string>

namespace dome {

// Bad input from the caller: files, shapes, arguments.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace dome
