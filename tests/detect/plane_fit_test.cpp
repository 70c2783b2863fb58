// smallest_eigenvector against Eigen's solver on random covariances shaped
// like surface patches (one small eigenvalue), edges and blobs.
#include "dome/detect/plane_fit.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "test_util.hpp"

namespace dome::detect {
namespace {

TEST(PlaneFit, SmallestEigenvectorMatchesEigen) {
  std::mt19937 rng(test::test_seed());
  std::uniform_real_distribution<double> u(-1, 1), e(0, 1);
  double worst = 0;
  int failures = 0, solved = 0;
  for (int t = 0; t < 20000; ++t) {
    const Eigen::Matrix3d Q =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    // Eigenvalues: a 3 cm patch (~2e-4) with noise from 1e-9 to 1e-5, or blobs.
    const double big = 2e-4 * (0.2 + e(rng));
    Eigen::Vector3d l(big, big * (0.05 + e(rng)), t % 4 == 0 ? big * e(rng) : 1e-9 + 1e-5 * e(rng));
    const Eigen::Matrix3d C = Q * l.asDiagonal() * Q.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    const Eigen::Vector3d want = es.eigenvectors().col(0);
    const double gap = (es.eigenvalues()(1) - es.eigenvalues()(0)) / es.eigenvalues()(2);
    Eigen::Vector3d got;
    if (!smallest_eigenvector(C, got)) {
      ++failures;
      EXPECT_LT(gap, 1e-6) << "refused a well-separated matrix";
      continue;
    }
    ++solved;
    EXPECT_NEAR(got.norm(), 1.0, 1e-12);
    if (gap > 1e-3) worst = std::max(worst, std::acos(std::min(1.0, std::fabs(got.dot(want)))));
  }
  std::printf("plane fit: %d solved, %d refused, worst angle %.3g rad\n", solved, failures, worst);
  EXPECT_LT(worst, 1e-6);  // radians; Eigen itself is not exact to better than ~1e-8
  EXPECT_GT(solved, 19000);
}

TEST(PlaneFit, DegenerateInputsAreRefused) {
  Eigen::Vector3d n;
  EXPECT_FALSE(smallest_eigenvector(Eigen::Matrix3d::Zero(), n));
  EXPECT_FALSE(smallest_eigenvector(Eigen::Matrix3d::Identity(), n));  // no unique normal
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 1) = std::nan("");
  EXPECT_FALSE(smallest_eigenvector(nan, n));
  // A line (rank 1): every direction across it is a normal.
  const Eigen::Vector3d d(1, 2, 3);
  EXPECT_FALSE(smallest_eigenvector(d * d.transpose(), n));
  // A plane z = 0 spread: the normal is z.
  EXPECT_TRUE(smallest_eigenvector(Eigen::Vector3d(1, 2, 1e-6).asDiagonal(), n));
  EXPECT_NEAR(std::fabs(n.z()), 1.0, 1e-12);
}

}  // namespace
}  // namespace dome::detect
