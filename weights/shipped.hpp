// Dome's own trained weights (issue 6, docs/model-cards/): where they are
// found at run time, so that `dome detect`, `dome demo` and embedding programs
// can use them by model name.
//
// Search order: the folder named by the environment variable
// DOME_WEIGHTS_DIR; the installed copy (<prefix>/share/dome/weights); the
// source tree's weights/shipped/ (a build that was never installed).
#pragma once

#include <string>
#include <vector>

namespace dome {

// The folders searched, in order (existing or not).
std::vector<std::string> shipped_weights_search_path();

// The file of a shipped model, e.g. "lenet-15-relu" -> .../lenet-15-relu.dwt.
// Throws dome::Error naming every folder searched when it is in none.
std::string shipped_weights_file(const std::string& model);

// The shipped models' names, in the order docs/model-cards lists them.
const std::vector<std::string>& shipped_model_names();

}  // namespace dome
