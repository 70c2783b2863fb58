// Importer for OpenVINO IR (.xml network + .bin weights) of the LeNet
// family, in the layer-and-blob form of IR versions 2 to 7 (GPD ships IR v2
// and v4 files): Input, Convolution, Pooling (max), ReLU, Reshape / Flatten,
// FullyConnected, SoftMax, Sigmoid. Each weighted layer's <blobs> give byte
// offsets and sizes of its FP32 weights (OIHW / OI) and biases in the .bin.
// IR v10 and later (opset layers with Const inputs) is refused.
#pragma once

#include <string>

#include "dome/weights/import_common.hpp"

namespace dome::import {

WeightFile import_openvino(const std::string& xml, const std::string& bin,
                           const ImportOptions& options = {});

// From the files' contents; `where` names the source in errors.
WeightFile import_openvino_bytes(const std::string& xml_text, const std::string& bin_bytes,
                                 const ImportOptions& options, const std::string& where,
                                 nlohmann::json source);

}  // namespace dome::import
