// Grid normals against PCL's NormalEstimation, exact and subsampled, and the
// grid radius search against brute force.
#include "dome/detect/normals.hpp"

#include <pcl/features/normal_3d.h>

#include <random>

#include "dome/detect/grid_index.hpp"
#include "test_util.hpp"

namespace dome::detect {
namespace {

// A noisy 3 mm-spaced patch of a 4 cm-radius cylinder and a plane.
std::vector<Eigen::Vector3f> surface(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.0005f);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 40; ++j) {
      const float a = -1.2f + 0.075f * i * 0.5f, z = 0.003f * j;
      p.emplace_back(0.04f * std::cos(a) + noise(rng), 0.04f * std::sin(a) + noise(rng), z);
      p.emplace_back(0.08f + 0.003f * i, -0.05f + 0.003f * j, noise(rng));
    }
  return p;
}

TEST(Normals, MatchPclExactlyAndSubsampledClosely) {
  const auto pts = surface(test::test_seed());
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pts) cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->width = static_cast<uint32_t>(cloud->size());
  cloud->height = 1;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setRadiusSearch(0.03);
  pcl::PointCloud<pcl::Normal> ref;
  ne.compute(ref);
  ThreadPool pool(2);
  const auto exact = estimate_normals(pts, 0.03, pool, 0);
  const auto sub = estimate_normals(pts, 0.03, pool, 0.006);
  double worst_exact = 0, mean_sub = 0;
  int n = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f r(ref[i].normal_x, ref[i].normal_y, ref[i].normal_z);
    if (!r.allFinite()) continue;
    worst_exact =
        std::max(worst_exact, std::acos(std::min(1.f, std::fabs(r.dot(exact[i])))) * 180 / M_PI);
    mean_sub += std::acos(std::min(1.f, std::fabs(r.dot(sub[i])))) * 180 / M_PI;
    ++n;
  }
  mean_sub /= n;
  std::printf("normals vs PCL: exact worst %.3g deg, subsampled mean %.3g deg over %d points\n",
              worst_exact, mean_sub, n);
  EXPECT_LT(worst_exact, 0.05);
  EXPECT_LT(mean_sub, 1.0);
  // Same result for any thread count.
  ThreadPool one(1);
  EXPECT_TRUE(estimate_normals(pts, 0.03, one, 0.006) == sub);
}

TEST(GridIndex, RadiusSearchEqualsBruteForce) {
  const auto pts = surface(test::test_seed() + 1);
  const GridIndex grid(pts, 0.01);
  std::vector<int> idx;
  std::vector<float> d2;
  for (size_t q = 0; q < pts.size(); q += 97)
    for (double r : {0.005, 0.03, 0.11}) {
      grid.radius_search(pts[q], r, idx, d2);
      std::vector<int> brute;
      for (size_t i = 0; i < pts.size(); ++i)
        if ((pts[i] - pts[q]).squaredNorm() < static_cast<float>(r * r))
          brute.push_back(static_cast<int>(i));
      std::sort(idx.begin(), idx.end());
      EXPECT_EQ(idx, brute) << q << " " << r;
    }
}

}  // namespace
}  // namespace dome::detect
