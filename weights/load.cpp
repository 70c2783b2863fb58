#include "dome/weights/load.hpp"

namespace dome {

Network load_network(const std::string& path, const ModelDesc& expected,
                     const NetworkOptions& options) {
  const WeightFile w = WeightFile::read(path);
  w.require_model(expected, path);
  return Network(w.model, w.tensors, options);
}

Network load_network(const std::string& path, const NetworkOptions& options) {
  const WeightFile w = WeightFile::read(path);
  return Network(w.model, w.tensors, options);
}

}  // namespace dome
