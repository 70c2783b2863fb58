// Loading the GPD krylon fixture and comparing images channel by channel.
#pragma once

#include <Eigen/Core>
#include <fstream>
#include <string>
#include <vector>

#include "dome/encoders/cloud.hpp"
#include "dome/encoders/frames_io.hpp"
#include "test_util.hpp"

namespace dome::test {

inline std::string krylon(const std::string& file) {
  return shared_dir() + "/fixtures/gpd-krylon/" + file;
}

// The preprocessed cloud (x y z nx ny nz float32 rows), GPD's point order.
inline void load_krylon_cloud(Eigen::Matrix3Xf& points, Eigen::Matrix3Xf& normals) {
  std::ifstream in(krylon("krylon_preprocessed_normals.f32"), std::ios::binary);
  std::vector<float> v(3366 * 6);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
  const Eigen::Index n = static_cast<Eigen::Index>(in.gcount() / 24);
  points.resize(3, n);
  normals.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      points(k, i) = v[i * 6 + k];
      normals(k, i) = v[i * 6 + 3 + k];
    }
}

struct ChannelDiff {
  size_t pixels = 0, equal = 0, off_by_one = 0, worse = 0;
  int max_abs = 0;
  double sum_abs = 0;
  size_t nonzero_a = 0, nonzero_b = 0, nonzero_mismatch = 0;
  double mean_abs() const { return pixels ? sum_abs / pixels : 0; }
  double equal_fraction() const { return pixels ? double(equal) / pixels : 0; }
  double nonzero_mismatch_fraction() const {
    return pixels ? double(nonzero_mismatch) / pixels : 0;
  }
};

// Per channel of images a vs b (same count, size and channels).
inline std::vector<ChannelDiff> diff_channels(const std::vector<cv::Mat>& a,
                                              const std::vector<cv::Mat>& b) {
  const int C = a.at(0).channels();
  std::vector<ChannelDiff> d(C);
  for (size_t n = 0; n < a.size() && n < b.size(); ++n)
    for (int r = 0; r < a[n].rows; ++r)
      for (int c = 0; c < a[n].cols; ++c)
        for (int ch = 0; ch < C; ++ch) {
          const int va = a[n].ptr<uint8_t>(r)[c * C + ch], vb = b[n].ptr<uint8_t>(r)[c * C + ch];
          ChannelDiff& x = d[ch];
          const int e = std::abs(va - vb);
          ++x.pixels;
          x.equal += e == 0;
          x.off_by_one += e == 1;
          x.worse += e > 1;
          x.max_abs = std::max(x.max_abs, e);
          x.sum_abs += e;
          x.nonzero_a += va != 0;
          x.nonzero_b += vb != 0;
          x.nonzero_mismatch += (va != 0) != (vb != 0);
        }
  return d;
}

}  // namespace dome::test
