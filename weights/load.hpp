// Loading a network from a native weight file in one call.
#pragma once

#include <string>

#include "dome/engine/network.hpp"
#include "dome/weights/weight_file.hpp"

namespace dome {

// Reads and validates `path`, checks that it holds `expected` (error with both
// models' shapes otherwise) and builds the network.
Network load_network(const std::string& path, const ModelDesc& expected,
                     const NetworkOptions& options = {});

// The same for whatever model the file describes.
Network load_network(const std::string& path, const NetworkOptions& options = {});

}  // namespace dome
