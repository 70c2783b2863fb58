#include "dome/encoders/proposal_maps.hpp"

#include <emmintrin.h>  // SSE2 streaming stores: baseline x86-64

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dome/engine/error.hpp"

namespace dome {

namespace {

// (column axis, row axis, depth axis) of each view.
constexpr int kAxes[3][3] = {{0, 1, 2}, {1, 2, 0}, {0, 2, 1}};

bool close(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::max(std::fabs(a), std::fabs(b)));
}

}  // namespace

int ProposalEncoderParams::map_size() const {
  return static_cast<int>(std::lround(cube_extent / metres_per_pixel));
}

void ProposalEncoderParams::validate() const {
  if (!(cube_extent > 0) || !std::isfinite(cube_extent))
    throw Error("proposal encoder: cube_extent must be positive");
  if (!(metres_per_pixel > 0) || !std::isfinite(metres_per_pixel))
    throw Error("proposal encoder: metres_per_pixel must be positive");
  const double ratio = cube_extent / metres_per_pixel;
  if (std::fabs(ratio - std::round(ratio)) > 1e-6 * ratio || ratio < 1 || ratio > 8192)
    throw Error("proposal encoder: cube_extent / metres_per_pixel must be an integer in 1..8192");
  if (!point_of_interest.allFinite()) throw Error("proposal encoder: point_of_interest not finite");
  if (crop_size < 2 || crop_size > 1024 || crop_size % 2)
    throw Error("proposal encoder: crop_size must be even, 2..1024");
  if (!(value_scale > 0) || !std::isfinite(value_scale))
    throw Error("proposal encoder: value_scale must be positive");
}

nlohmann::json ProposalEncoderParams::to_json() const {
  return {
      {"kind", "three-view-height-maps"},
      {"cube_extent", cube_extent},
      {"metres_per_pixel", metres_per_pixel},
      {"point_of_interest", {point_of_interest.x(), point_of_interest.y(), point_of_interest.z()}},
      {"crop_size", crop_size},
      {"value_scale", value_scale},
      {"views",
       "v0 along +z (cols x, rows y), v1 along +x (cols y, rows z), v2 along +y (cols x, rows z)"}};
}

ProposalEncoderParams ProposalEncoderParams::from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw Error("proposal encoder: parameters must be a JSON object");
  if (j.value("kind", std::string()) != "three-view-height-maps")
    throw Error("proposal encoder: kind must be \"three-view-height-maps\"");
  auto num = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number())
      throw Error(std::string("proposal encoder: missing number ") + key);
    return j[key].get<double>();
  };
  ProposalEncoderParams p;
  p.cube_extent = num("cube_extent");
  p.metres_per_pixel = num("metres_per_pixel");
  p.value_scale = num("value_scale");
  if (!j.contains("crop_size") || !j["crop_size"].is_number_integer())
    throw Error("proposal encoder: missing integer crop_size");
  p.crop_size = j["crop_size"].get<int>();
  const auto& poi = j.contains("point_of_interest") ? j["point_of_interest"] : nlohmann::json();
  if (!poi.is_array() || poi.size() != 3)
    throw Error("proposal encoder: point_of_interest must be 3 numbers");
  for (int k = 0; k < 3; ++k) {
    if (!poi[k].is_number()) throw Error("proposal encoder: point_of_interest must be 3 numbers");
    p.point_of_interest[k] = poi[k].get<double>();
  }
  p.validate();
  return p;
}

bool ProposalEncoderParams::operator==(const ProposalEncoderParams& o) const {
  return close(cube_extent, o.cube_extent) && close(metres_per_pixel, o.metres_per_pixel) &&
         close(point_of_interest.x(), o.point_of_interest.x()) &&
         close(point_of_interest.y(), o.point_of_interest.y()) &&
         close(point_of_interest.z(), o.point_of_interest.z()) && crop_size == o.crop_size &&
         close(value_scale, o.value_scale);
}

void record_proposal_encoder(nlohmann::json& metadata, const ProposalEncoderParams& params) {
  params.validate();
  if (!metadata.is_object()) metadata = nlohmann::json::object();
  metadata["encoder"] = params.to_json();
}

void check_proposal_encoder(const nlohmann::json& metadata, const ProposalEncoderParams& params) {
  if (!metadata.is_object() || !metadata.contains("encoder"))
    throw Error("proposal encoder: the weight file's metadata has no \"encoder\" record");
  const ProposalEncoderParams rec = ProposalEncoderParams::from_json(metadata["encoder"]);
  auto fail = [](const std::string& field, double want, double got) {
    throw Error("proposal encoder: " + field + " is " + std::to_string(got) +
                " but the weights were trained with " + std::to_string(want));
  };
  if (!close(rec.cube_extent, params.cube_extent))
    fail("cube_extent", rec.cube_extent, params.cube_extent);
  if (!close(rec.metres_per_pixel, params.metres_per_pixel))
    fail("metres_per_pixel", rec.metres_per_pixel, params.metres_per_pixel);
  for (int k = 0; k < 3; ++k)
    if (!close(rec.point_of_interest[k], params.point_of_interest[k]))
      fail("point_of_interest[" + std::to_string(k) + "]", rec.point_of_interest[k],
           params.point_of_interest[k]);
  if (rec.crop_size != params.crop_size) fail("crop_size", rec.crop_size, params.crop_size);
  if (!close(rec.value_scale, params.value_scale))
    fail("value_scale", rec.value_scale, params.value_scale);
}

ThreeViewMaps::ThreeViewMaps(const ProposalEncoderParams& params, const EncoderCloud& cloud)
    : params_(params) {
  params_.validate();
  build(cloud.x(), cloud.y(), cloud.z(), cloud.size(), 1);
}

ThreeViewMaps::ThreeViewMaps(const ProposalEncoderParams& params, const Eigen::Matrix3Xf& points)
    : params_(params) {
  params_.validate();
  build(points.data(), points.data() + 1, points.data() + 2, static_cast<size_t>(points.cols()), 3);
}

bool ThreeViewMaps::pixel(const Eigen::Vector3d& p, int view, int& row, int& col) const {
  const double half = params_.cube_extent / 2;
  const int a = kAxes[view][0], b = kAxes[view][1];
  const double fc = (p[a] - (params_.point_of_interest[a] - half)) / params_.metres_per_pixel;
  const double fr = (p[b] - (params_.point_of_interest[b] - half)) / params_.metres_per_pixel;
  if (!(fc >= 0 && fc < size_ && fr >= 0 && fr < size_)) return false;
  col = static_cast<int>(fc);
  row = static_cast<int>(fr);
  return true;
}

bool ThreeViewMaps::contains(const Eigen::Vector3d& p) const {
  int row, col;
  for (int v = 0; v < 3; ++v)
    if (!pixel(p, v, row, col)) return false;
  return true;
}

void ThreeViewMaps::build(const float* x, const float* y, const float* z, size_t n, size_t stride) {
  size_ = params_.map_size();
  const int pad = params_.crop_size / 2;
  padded_ = size_ + 2 * pad;
  for (auto& m : maps_) m.assign(static_cast<size_t>(padded_) * padded_, 0.f);
  const double half = params_.cube_extent / 2;
  const Eigen::Vector3d lo = params_.point_of_interest.array() - half;
  const Eigen::Vector3d hi = params_.point_of_interest.array() + half;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(x[i * stride], y[i * stride], z[i * stride]);
    if (!p.allFinite() || (p.array() < lo.array()).any() || (p.array() >= hi.array()).any()) {
      ++outside_;
      continue;
    }
    for (int v = 0; v < 3; ++v) {
      int row, col;
      if (!pixel(p, v, row, col)) continue;  // rounding at the far face
      const int d = kAxes[v][2];
      const float h =
          static_cast<float>(params_.value_scale * (hi[d] - p[d]) / params_.cube_extent);
      float& m = maps_[v][static_cast<size_t>(row + pad) * padded_ + col + pad];
      m = std::max(m, h);
    }
  }
}

std::vector<float> ThreeViewMaps::map(int view) const {
  if (view < 0 || view > 2) throw Error("three-view maps: view must be 0, 1 or 2");
  const int pad = params_.crop_size / 2;
  std::vector<float> out(static_cast<size_t>(size_) * size_);
  for (int r = 0; r < size_; ++r)
    std::memcpy(&out[static_cast<size_t>(r) * size_],
                &maps_[view][static_cast<size_t>(r + pad) * padded_ + pad], sizeof(float) * size_);
  return out;
}

namespace {

constexpr size_t kStreamBytes = size_t(8) << 20;

// rows x rows floats from a map with row stride `stride` into a contiguous,
// 16-byte aligned window (rows % 4 == 0), bypassing the caches.
void copy_rows_streaming(const float* src, int stride, float* dst, int rows) {
  for (int r = 0; r < rows; ++r) {
    const float* s = src + static_cast<size_t>(r) * stride;
    float* d = dst + static_cast<size_t>(r) * rows;
    for (int j = 0; j < rows; j += 4) _mm_stream_ps(d + j, _mm_loadu_ps(s + j));
  }
}

}  // namespace

CropStats ThreeViewMaps::crop(const std::vector<Eigen::Vector3d>& samples, Tensor& batch,
                              ThreadPool& pool) const {
  const int c = params_.crop_size, N = static_cast<int>(samples.size());
  const Shape want = {N, 3, c, c};
  if (batch.shape() != want)
    throw Error("proposal crops: batch tensor has shape " + shape_to_string(batch.shape()) +
                ", expected " + shape_to_string(want));
  CropStats stats;
  stats.samples = samples.size();
  stats.flags.assign(samples.size(), 0);
  // A batch much larger than the caches is written with streaming stores:
  // no read of the destination lines and no eviction of the maps, about
  // twice the copy rate. Smaller batches stay cached for the network.
  const size_t bytes = sizeof(float) * batch.size();
  const bool stream =
      bytes >= kStreamBytes && c % 4 == 0 && reinterpret_cast<uintptr_t>(batch.data()) % 16 == 0;
  auto crop_one = [&](int n) {
    float* out = batch.item(n);
    for (int v = 0; v < 3; ++v) {
      int row, col;
      float* dst = out + static_cast<size_t>(v) * c * c;
      if (!samples[n].allFinite() || !pixel(samples[n], v, row, col)) {
        std::memset(out, 0, sizeof(float) * 3 * c * c);
        stats.flags[n] = 1;
        return;
      }
      // Padded map: the window's top-left is (row, col) in padded coordinates.
      const float* src = maps_[v].data() + static_cast<size_t>(row) * padded_ + col;
      if (stream) {
        copy_rows_streaming(src, padded_, dst, c);
      } else {
        for (int r = 0; r < c; ++r)
          std::memcpy(dst + static_cast<size_t>(r) * c, src + static_cast<size_t>(r) * padded_,
                      sizeof(float) * c);
      }
    }
  };
  pool.parallel_for(N, [&](int n, int) {
    crop_one(n);
    // Streaming stores are weakly ordered: fenced before the pool's handover,
    // also after a sample that ended early (outside the cube). (One fence
    // per 16 samples measured no faster in the suite.)
    if (stream) _mm_sfence();
  });
  for (uint8_t f : stats.flags) stats.outside += f;
  return stats;
}

CropStats ThreeViewMaps::crop(const std::vector<Eigen::Vector3d>& samples, Tensor& batch,
                              int threads) const {
  if (threads < 1) throw Error("proposal crops: threads must be >= 1");
  ThreadPool pool(threads);
  return crop(samples, batch, pool);
}

}  // namespace dome
