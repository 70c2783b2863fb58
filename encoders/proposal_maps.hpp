// The proposal network's input (SPEC section 4): once per cloud, three
// orthographic height maps of the cloud in the camera frame over a cube
// centred on a point of interest; per sampled point, three crop x crop windows
// centred on the point's pixel, copied into an NCHW batch tensor {N, 3, c, c}.
//
// View v looks along one camera axis from the cube's near face: v0 along +z
// (columns x, rows y), v1 along +x (columns y, rows z), v2 along +y (columns
// x, rows z). Pixel (row, col) = floor((p_row_axis - lo) / mpp),
// floor((p_col_axis - lo) / mpp) with lo = poi - extent/2. Value = value_scale
// * max over the pixel's points of (hi_depth - p_depth) / extent, i.e. 1 at the
// near face, 0 at the far face and where empty (bright = near, like GPD's
// height maps).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "dome/encoders/cloud.hpp"
#include "dome/engine/tensor.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome {

struct ProposalEncoderParams {
  double cube_extent = 0.40;         // side of the cube, metres
  double metres_per_pixel = 0.0025;  // cube_extent / metres_per_pixel must be an integer
  Eigen::Vector3d point_of_interest = Eigen::Vector3d(0, 0, 0.5);  // camera frame
  int crop_size = 60;                                              // even
  double value_scale = 255;                                        // height 0..1 times this

  int map_size() const;   // pixels per side
  void validate() const;  // throws dome::Error
  nlohmann::json to_json() const;
  static ProposalEncoderParams from_json(const nlohmann::json& j);  // throws dome::Error
  bool operator==(const ProposalEncoderParams& o) const;
};

// Records the parameters under metadata["encoder"] (a weight file's metadata).
void record_proposal_encoder(nlohmann::json& metadata, const ProposalEncoderParams& params);
// Throws dome::Error unless metadata["encoder"] exists and equals `params`
// (numbers to 1e-9 relative), naming the first field that differs.
void check_proposal_encoder(const nlohmann::json& metadata, const ProposalEncoderParams& params);

struct CropStats {
  size_t samples = 0;
  size_t outside = 0;          // sample outside the cube: zero crop, flagged
  std::vector<uint8_t> flags;  // per sample, 1 = outside
};

class ThreeViewMaps {
 public:
  // Builds the maps from the cloud's points (camera frame); points outside the
  // cube are ignored (counted in points_outside()).
  ThreeViewMaps(const ProposalEncoderParams& params, const EncoderCloud& cloud);
  ThreeViewMaps(const ProposalEncoderParams& params, const Eigen::Matrix3Xf& points);

  const ProposalEncoderParams& params() const { return params_; }
  size_t points_outside() const { return outside_; }
  // True when p (camera frame) has a pixel in all three views, i.e. lies
  // inside the cube; only such points get a crop.
  bool contains(const Eigen::Vector3d& p) const;
  // The unpadded map of view v, map_size() x map_size(), row-major.
  std::vector<float> map(int view) const;

  // batch must be {samples.size(), 3, crop, crop}. Results are the same for
  // every pool size.
  CropStats crop(const std::vector<Eigen::Vector3d>& samples, Tensor& batch,
                 ThreadPool& pool) const;
  CropStats crop(const std::vector<Eigen::Vector3d>& samples, Tensor& batch, int threads = 1) const;

 private:
  void build(const float* x, const float* y, const float* z, size_t n, size_t stride);
  // Pixel of p in view v; false when p is outside the cube.
  bool pixel(const Eigen::Vector3d& p, int view, int& row, int& col) const;

  ProposalEncoderParams params_;
  int size_ = 0, padded_ = 0;
  std::vector<float> maps_[3];  // padded by crop/2 on every side, zeros
  size_t outside_ = 0;
};

}  // namespace dome
