// Importer for GPD's raw weight folders (models/lenet/<N>channels/params in
// GPD): one little-endian float32 file per tensor, conv1_weights.bin,
// conv1_biases.bin, conv2_*, ip1_*, ip2_*, in the order GPD's EigenClassifier
// reads them (see docs/importers.md for every transpose).
#pragma once

#include <map>
#include <string>

#include "dome/weights/import_common.hpp"

namespace dome::import {

// The eight file names, in reading order.
const std::vector<std::string>& gpd_file_names();

// Reads DIR/<file> for every name; the error lists every missing file.
WeightFile import_gpd(const std::string& dir, const ImportOptions& options = {});

// Same from in-memory contents keyed by file name (for tests and fuzzing);
// `where` names the source in errors.
WeightFile import_gpd_files(const std::map<std::string, std::string>& files,
                            const ImportOptions& options, const std::string& where,
                            nlohmann::json source);

}  // namespace dome::import
