// Importer for Caffe models of the LeNet family: a .prototxt (text, the
// network) and a .caffemodel (binary NetParameter holding the trained
// blobs, matched to the prototxt's layers by name, as Caffe does). Layers:
// Input / MemoryData (or the net-level input fields), Convolution, Pooling
// MAX, InnerProduct, ReLU, Sigmoid, Softmax, Dropout (identity at test time).
// Only the V2 'layer' format is read.
#pragma once

#include <string>

#include "dome/weights/import_common.hpp"

namespace dome::import {

WeightFile import_caffe(const std::string& prototxt, const std::string& caffemodel,
                        const ImportOptions& options = {});

// From the files' contents; `where` names the source in errors.
WeightFile import_caffe_bytes(const std::string& prototxt_text, const std::string& caffemodel_bytes,
                              const ImportOptions& options, const std::string& where,
                              nlohmann::json source);

}  // namespace dome::import
