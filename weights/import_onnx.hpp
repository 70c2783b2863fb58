// Importer for ONNX models of Dome's networks as PyTorch exports them
// (opset 9 to 17): Conv, MaxPool, Relu, Flatten / Reshape, Gemm or
// MatMul + Add, Softmax, Sigmoid, with the weights as initializers. The graph
// must be the single chain from the one input to the one output; anything
// else is refused with the node's name.
#pragma once

#include <string>

#include "dome/weights/import_common.hpp"

namespace dome::import {

constexpr int kOnnxMinOpset = 9;
constexpr int kOnnxMaxOpset = 17;

WeightFile import_onnx(const std::string& path, const ImportOptions& options = {});

// From the file's bytes; `where` names the source in errors, `source` is the
// start of metadata["source"].
WeightFile import_onnx_bytes(const std::string& bytes, const ImportOptions& options,
                             const std::string& where, nlohmann::json source);

}  // namespace dome::import
