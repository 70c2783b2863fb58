// GPD-compatible grasp images (15, 12 and 3 channels) and the 4-channel image
// of QD's grasp classifier, written straight into an NCHW float batch tensor.
//
// Conventions (docs/encoders.md has the full description): hand frame
// p_h = R^T (p - sample); points strictly inside the image cuboid and within
// GPD's neighbourhood radius max(volume_depth, volume_height/2, volume_width)
// of the sample are used; cell = min(floor(u / (1/size)), size-1), row =
// size-1 - cell(first), col = cell(second); 3x3 dilation; min-max scaling of
// each image to 0..255 (round half to even). Tensor values are those 8-bit
// values as floats (0..255), which is what GPD's classifier feeds its network.
// Channel order: per projection i, 15ch: 5i+0..2 normals |n.approach|,
// |n.binormal|, |n.axis|, 5i+3 height map, 5i+4 occlusion; 12ch: the same
// without occlusion; 3ch: projection 0 normals; 4ch: projection 0 normals +
// height map (= channels 0-3 of the 12-channel image).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "dome/encoders/cloud.hpp"
#include "dome/encoders/geometry.hpp"
#include "dome/engine/tensor.hpp"
#include "dome/engine/thread_pool.hpp"

namespace dome {

enum class GraspImageKind { Gpd15, Gpd12, Gpd3, Qd4 };

int grasp_image_channels(GraspImageKind kind);
GraspImageKind grasp_image_kind_from_channels(int channels);  // throws dome::Error
const char* grasp_image_kind_name(GraspImageKind kind);       // "15ch", "12ch", "3ch", "4ch"

struct GraspEncodeStats {
  size_t candidates = 0;
  // Candidates with no cloud point in their closing region (bottom < x < top,
  // |y - center| < (outer diameter - 2 finger widths) / 2, |z| < hand_height):
  // their image is all zero and flagged here, they are not an error.
  size_t empty_candidates = 0;
  std::vector<uint8_t> empty;    // per candidate, 1 = empty (zero image)
  size_t points_in_cuboids = 0;  // sum over candidates (with multiplicity)
  size_t occlusion_points = 0;   // occluded 3 mm voxels in the cuboids (15ch)
};

// The occlusion channels (15ch). GPD draws random points along a ray away from
// the camera behind every neighbourhood point and jitters them randomly; Dome
// takes the same 3 mm voxels at evenly spaced steps and outputs the per-pixel
// median of `realizations` images with hash-determined jitter: deterministic,
// see occlusion.cpp and docs/encoders.md.
struct OcclusionParams {
  double voxel_size = 0.003;  // GPD's 3 mm voxels
  int steps = 0;              // 0: floor(shadow_length / voxel_size), GPD's count (33)
  int realizations = 3;       // odd, 1..15
};

// The corner shift of occluded voxel (ix, iy, iz) (integer 3 mm indices) in
// jitter image `realization`, in units of 0.3 voxel along (1, 1, 1): a
// quantile of N(0, 1) picked by a hash, the same for every call.
double occlusion_jitter(int ix, int iy, int iz, int realization);

class GraspImageEncoder {
 public:
  explicit GraspImageEncoder(GraspImageKind kind, ImageGeometry image = {}, HandGeometry hand = {},
                             OcclusionParams occlusion = {});

  GraspImageKind kind() const { return kind_; }
  int channels() const { return grasp_image_channels(kind_); }
  int image_size() const { return image_.image_size; }
  const ImageGeometry& image_geometry() const { return image_; }
  const HandGeometry& hand_geometry() const { return hand_; }
  // GPD's neighbourhood radius and shadow length.
  double neighbourhood_radius() const;
  // A world-frame axis-aligned box holding every cloud point that frame f's
  // image can depend on (the cuboid and closing region; for 15ch the whole
  // neighbourhood, which casts the occlusion). An encoder cloud made of a
  // superset of these points gives the same image (grasp_image_region.cpp).
  void region_box(const HandFrame& f, Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;

  // Encodes frames[i] into batch.item(i). batch must have shape
  // {frames.size(), channels(), size, size}. If images is not null it receives
  // one CV_8UC(channels()) size x size image per frame (GPD's HWC layout).
  // Results are identical for every pool size.
  GraspEncodeStats encode(const EncoderCloud& cloud, const std::vector<HandFrame>& frames,
                          Tensor& batch, ThreadPool& pool,
                          std::vector<cv::Mat>* images = nullptr) const;
  GraspEncodeStats encode(const EncoderCloud& cloud, const std::vector<HandFrame>& frames,
                          Tensor& batch, int threads = 1,
                          std::vector<cv::Mat>* images = nullptr) const;

 private:
  GraspImageKind kind_;
  ImageGeometry image_;
  HandGeometry hand_;
  OcclusionParams occlusion_;
};

// HWC 8-bit image (GPD layout) of one NCHW float item holding 0..255 values.
cv::Mat tensor_item_to_mat(const Tensor& batch, int n);

}  // namespace dome
