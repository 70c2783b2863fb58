#include "dome/weights/shipped.hpp"

#include <sys/stat.h>

#include <cstdlib>

#include "dome/engine/error.hpp"

#ifndef DOME_INSTALLED_WEIGHTS_DIR
#define DOME_INSTALLED_WEIGHTS_DIR ""
#endif
#ifndef DOME_SOURCE_WEIGHTS_DIR
#define DOME_SOURCE_WEIGHTS_DIR ""
#endif

namespace dome {
namespace {

bool is_file(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

std::vector<std::string> shipped_weights_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("DOME_WEIGHTS_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  for (const char* d : {DOME_INSTALLED_WEIGHTS_DIR, DOME_SOURCE_WEIGHTS_DIR})
    if (*d != '\0') dirs.emplace_back(d);
  return dirs;
}

const std::vector<std::string>& shipped_model_names() {
  static const std::vector<std::string> names = {"lenet-15-relu", "lenet-12-relu", "lenet-3-relu",
                                                 "lenet-4-relu", "psn-196-relu"};
  return names;
}

std::string shipped_weights_file(const std::string& model) {
  bool known = false;
  for (const auto& n : shipped_model_names()) known = known || n == model;
  if (!known) {
    std::string list;
    for (const auto& n : shipped_model_names()) list += (list.empty() ? "" : ", ") + n;
    throw Error("no shipped weights for model '" + model + "' (Dome ships " + list + ")");
  }
  std::string searched;
  for (const auto& dir : shipped_weights_search_path()) {
    const std::string path = dir + "/" + model + ".dwt";
    if (is_file(path)) return path;
    searched += "\n  " + path;
  }
  throw Error("shipped weights for '" + model + "' not found; searched:" + searched +
              "\n(set DOME_WEIGHTS_DIR to the folder holding " + model +
              ".dwt, or give a weight file explicitly)");
}

}  // namespace dome
