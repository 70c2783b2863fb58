#include "reference_encoders.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <set>
#include <tuple>

namespace dome::reference {

namespace {

// GPD's final steps on a float image: 3x3 dilation, min-max to 0..1, x255.
cv::Mat finish(const cv::Mat& f) {
  cv::Mat d, n, u;
  cv::dilate(f, d, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::normalize(d, n, 0, 1, cv::NORM_MINMAX, CV_32F);
  n.convertTo(u, CV_8U, 255);
  return u;
}

struct Unit {
  double u[3];
  int cell[3];
};

// Unit coordinates and cells of hand-frame points, GPD's divisions.
Unit unit_of(const Eigen::Vector3d& h, const HandFrame& f, const ImageGeometry& g) {
  Unit x;
  x.u[0] = (h.x() - f.bottom) / g.volume_depth;
  x.u[1] = (h.y() - (f.center - g.volume_width / 2)) / g.volume_width;
  x.u[2] = (h.z() + g.volume_height) / (2 * g.volume_height);
  for (int k = 0; k < 3; ++k)
    x.cell[k] =
        std::min(static_cast<int>(std::floor(x.u[k] / (1.0 / g.image_size))), g.image_size - 1);
  return x;
}

bool in_cuboid(const Eigen::Vector3d& h, const HandFrame& f, const ImageGeometry& g) {
  return h.x() > f.bottom && h.x() < f.bottom + g.volume_depth &&
         h.y() > f.center - g.volume_width / 2 && h.y() < f.center + g.volume_width / 2 &&
         h.z() > -g.volume_height && h.z() < g.volume_height;
}

// Projection p: (first, second, value) unit-coordinate indices.
constexpr int kProj[3][3] = {{0, 1, 2}, {2, 1, 0}, {2, 0, 1}};

// A full S^3 voxel grid holding, per voxel, the indices (in order) of the
// items that fall in it; the projection of column (first, second) lists the
// items of all voxels along the value axis, back in item order.
struct VoxelGrid {
  int S;
  std::vector<std::vector<int>> cells;
  explicit VoxelGrid(int size) : S(size), cells(static_cast<size_t>(size) * size * size) {}
  void add(const int c[3], int item) {
    cells[(static_cast<size_t>(c[0]) * S + c[1]) * S + c[2]].push_back(item);
  }
  std::vector<int> column(int p, int a, int b) const {
    std::vector<int> items;
    for (int v = 0; v < S; ++v) {
      int c[3];
      c[kProj[p][0]] = a;
      c[kProj[p][1]] = b;
      c[kProj[p][2]] = v;
      const auto& list = cells[(static_cast<size_t>(c[0]) * S + c[1]) * S + c[2]];
      items.insert(items.end(), list.begin(), list.end());
    }
    std::sort(items.begin(), items.end());
    return items;
  }
};

}  // namespace

cv::Mat grasp_image(GraspImageKind kind, const Cloud& cloud, const HandFrame& f,
                    const ImageGeometry& g, const HandGeometry& hand, const OcclusionParams& occ) {
  const int S = g.image_size, C = grasp_image_channels(kind);
  const double radius = std::max({g.volume_depth, g.volume_height / 2, g.volume_width});
  const float r2 = static_cast<float>(radius * radius);
  const Eigen::Vector3f sf = f.sample.cast<float>();

  // Neighbourhood, sorted like PCL's radius search: distance, then index.
  std::vector<std::pair<float, int>> nb;
  for (int i = 0; i < cloud.points.cols(); ++i) {
    const Eigen::Vector3f p = cloud.points.col(i), n = cloud.normals.col(i);
    if (!p.allFinite() || !n.allFinite() || !(n.cast<double>().squaredNorm() >= 1e-12)) continue;
    const float dx = p.x() - sf.x(), dy = p.y() - sf.y(), dz = p.z() - sf.z();
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < r2) nb.push_back({d2, i});
  }
  std::sort(nb.begin(), nb.end());

  const Eigen::Matrix3d Rt = f.rotation.transpose();
  std::vector<Unit> units;
  std::vector<Eigen::Vector3f> mags;
  bool closing = false;
  VoxelGrid grid(S);
  const double half_gap = (hand.hand_outer_diameter - 2 * hand.finger_width) / 2;
  for (const auto& e : nb) {
    const Eigen::Vector3d h = Rt * (cloud.points.col(e.second).cast<double>() - f.sample);
    closing =
        closing || (h.x() > f.bottom && h.x() < f.top && std::fabs(h.y() - f.center) < half_gap &&
                    std::fabs(h.z()) < hand.hand_height);
    if (!in_cuboid(h, f, g)) continue;
    const Unit u = unit_of(h, f, g);
    grid.add(u.cell, static_cast<int>(units.size()));
    units.push_back(u);
    mags.push_back((Rt * cloud.normals.col(e.second).cast<double>()).cwiseAbs().cast<float>());
  }
  cv::Mat out(S, S, CV_8UC(C), cv::Scalar::all(0));
  if (!closing) return out;

  std::vector<cv::Mat> planes(C);
  const int projections = (kind == GraspImageKind::Gpd3 || kind == GraspImageKind::Qd4) ? 1 : 3;
  const int stride = kind == GraspImageKind::Gpd15 ? 5 : 4;
  for (int p = 0; p < projections; ++p) {
    cv::Mat normals(S, S, CV_32FC3, cv::Scalar::all(0)), height(S, S, CV_32FC1, cv::Scalar(0));
    for (int a = 0; a < S; ++a)
      for (int b = 0; b < S; ++b) {
        const std::vector<int> items = grid.column(p, a, b);
        if (items.empty()) continue;
        cv::Vec3f v(0, 0, 0);
        float avg = 0;
        int count = 0;
        for (int it : items) {
          const cv::Vec3f m(mags[it].x(), mags[it].y(), mags[it].z());
          if (v == cv::Vec3f(0, 0, 0)) {
            v = m;
          } else {
            const float norm = static_cast<float>(cv::norm(v));
            v = v + (m - v) / norm;
          }
          ++count;
          avg += (static_cast<float>(units[it].u[kProj[p][2]]) - avg) / count;
        }
        normals.at<cv::Vec3f>(S - 1 - a, b) = v;
        height.at<float>(S - 1 - a, b) = 1.f - avg;
      }
    std::vector<cv::Mat> n3;
    cv::split(finish(normals), n3);
    for (int k = 0; k < 3; ++k) planes[p * stride + k] = n3[k];
    if (kind != GraspImageKind::Gpd3) planes[p * stride + 3] = finish(height);
  }

  if (kind == GraspImageKind::Gpd15) {
    // Occluded voxels: every neighbourhood point seen by a camera, K steps
    // U = (k + 0.5) / K along shadow_length * (centroid - camera) / |...|.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& e : nb) centroid += cloud.points.col(e.second).cast<double>();
    centroid /= static_cast<double>(nb.size());
    const double h = occ.voxel_size;
    const int K = occ.steps > 0 ? occ.steps : static_cast<int>(std::floor(radius / h));
    std::set<std::tuple<int, int, int>> shadow;
    bool first = true;
    for (size_t c = 0; c < cloud.cameras.size(); ++c) {
      std::set<std::tuple<int, int, int>> set;
      bool seen = false;
      const Eigen::Vector3d sv = radius * (centroid - cloud.cameras[c]).normalized();
      for (const auto& e : nb) {
        if (!cloud.masks.empty() && !((cloud.masks[e.second] >> c) & 1u)) continue;
        seen = true;
        const Eigen::Vector3d p = cloud.points.col(e.second).cast<double>();
        for (int k = 0; k < K; ++k) {
          const double u = (k + 0.5) / K;
          set.insert({static_cast<int>((p.x() + u * sv.x()) * (1.0 / h)),
                      static_cast<int>((p.y() + u * sv.y()) * (1.0 / h)),
                      static_cast<int>((p.z() + u * sv.z()) * (1.0 / h))});
        }
      }
      if (!seen) continue;
      if (first) {
        shadow = set;
        first = false;
      } else {
        std::set<std::tuple<int, int, int>> both;
        std::set_intersection(shadow.begin(), shadow.end(), set.begin(), set.end(),
                              std::inserter(both, both.begin()));
        shadow = both;
      }
    }
    for (int p = 0; p < 3; ++p) {
      std::vector<cv::Mat> real;
      for (int r = 0; r < occ.realizations; ++r) {
        VoxelGrid sgrid(S);
        std::vector<Unit> su;
        for (const auto& v : shadow) {
          const auto [ix, iy, iz] = v;
          const double gshift = occlusion_jitter(ix, iy, iz, r) * 0.3 * h;
          const Eigen::Vector3d corner(ix * h, iy * h, iz * h);
          const Eigen::Vector3d hc =
              Rt * (corner - f.sample) + gshift * (Rt * Eigen::Vector3d::Ones());
          if (!in_cuboid(hc, f, g)) continue;
          const Unit u = unit_of(hc, f, g);
          sgrid.add(u.cell, static_cast<int>(su.size()));
          su.push_back(u);
        }
        cv::Mat mean(S, S, CV_32FC1, cv::Scalar(0)), mask(S, S, CV_8UC1, cv::Scalar(0));
        float top = 0;
        for (int a = 0; a < S; ++a)
          for (int b = 0; b < S; ++b) {
            const std::vector<int> items = sgrid.column(p, a, b);
            if (items.empty()) continue;
            float avg = 0;
            int count = 0;
            for (int it : items) avg += (static_cast<float>(su[it].u[kProj[p][2]]) - avg) / ++count;
            mean.at<float>(S - 1 - a, b) = avg;
            mask.at<uint8_t>(S - 1 - a, b) = 1;
            top = std::max(top, avg);
          }
        cv::Mat img(S, S, CV_32FC1, cv::Scalar(0));
        for (int y = 0; y < S; ++y)
          for (int x = 0; x < S; ++x)
            if (mask.at<uint8_t>(y, x)) img.at<float>(y, x) = top - mean.at<float>(y, x);
        real.push_back(finish(img));
      }
      cv::Mat med(S, S, CV_8UC1);
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
          std::vector<uint8_t> v;
          for (const auto& m : real) v.push_back(m.at<uint8_t>(y, x));
          std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
          med.at<uint8_t>(y, x) = v[v.size() / 2];
        }
      planes[p * 5 + 4] = med;
    }
  }
  cv::merge(planes, out);
  return out;
}

bool proposal_crop(const ProposalEncoderParams& prm, const Eigen::Matrix3Xf& points,
                   const Eigen::Vector3d& sample, std::vector<float>& out) {
  constexpr int axes[3][3] = {{0, 1, 2}, {1, 2, 0}, {0, 2, 1}};
  const int M = static_cast<int>(std::lround(prm.cube_extent / prm.metres_per_pixel));
  const int c = prm.crop_size;
  const double half = prm.cube_extent / 2;
  out.assign(static_cast<size_t>(3) * c * c, 0.f);
  for (int v = 0; v < 3; ++v) {
    const int a = axes[v][0], b = axes[v][1], d = axes[v][2];
    std::vector<float> map(static_cast<size_t>(M) * M, 0.f);
    for (int i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3d p = points.col(i).cast<double>();
      bool inside = p.allFinite();
      for (int k = 0; k < 3 && inside; ++k)
        inside = p[k] >= prm.point_of_interest[k] - half && p[k] < prm.point_of_interest[k] + half;
      if (!inside) continue;
      const double fc = (p[a] - (prm.point_of_interest[a] - half)) / prm.metres_per_pixel;
      const double fr = (p[b] - (prm.point_of_interest[b] - half)) / prm.metres_per_pixel;
      if (!(fc >= 0 && fc < M && fr >= 0 && fr < M)) continue;
      const float hv = static_cast<float>(
          prm.value_scale * (prm.point_of_interest[d] + half - p[d]) / prm.cube_extent);
      float& m = map[static_cast<size_t>(static_cast<int>(fr)) * M + static_cast<int>(fc)];
      m = std::max(m, hv);
    }
    const double fc = (sample[a] - (prm.point_of_interest[a] - half)) / prm.metres_per_pixel;
    const double fr = (sample[b] - (prm.point_of_interest[b] - half)) / prm.metres_per_pixel;
    if (!sample.allFinite() || !(fc >= 0 && fc < M && fr >= 0 && fr < M)) {
      std::fill(out.begin(), out.end(), 0.f);
      return false;
    }
    const int col = static_cast<int>(fc), row = static_cast<int>(fr);
    for (int y = 0; y < c; ++y)
      for (int x = 0; x < c; ++x) {
        const int my = row - c / 2 + y, mx = col - c / 2 + x;
        if (my >= 0 && my < M && mx >= 0 && mx < M)
          out[(static_cast<size_t>(v) * c + y) * c + x] = map[static_cast<size_t>(my) * M + mx];
      }
  }
  return true;
}

}  // namespace dome::reference
