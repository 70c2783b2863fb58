// The region the occlusion rays are clipped to (occlusion_mark_region): every
// position whose voxel's low corner can reach the cuboid lies in it, with the
// one-sided margins of world axes that do not straddle 0; and the fast
// encoder still agrees with the (unclipped) reference twin for scenes in
// every world octant.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/synthetic_scene.hpp"
#include "fixture_util.hpp"
#include "reference_encoders.hpp"
#include "test_util.hpp"

namespace dome::test {
namespace {

// A random orthonormal matrix (Gram-Schmidt of random columns).
void random_rotation(std::mt19937& rng, double R[3][3]) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Vector3d a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
  a.normalize();
  b = (b - a.dot(b) * a).normalized();
  const Eigen::Vector3d c = a.cross(b);
  for (int k = 0; k < 3; ++k) {
    R[0][k] = a[k];
    R[1][k] = b[k];
    R[2][k] = c[k];
  }
}

void to_hand(const grasp_detail::Setup& st, const double q[3], double out[3]) {
  st.to_hand(q[0], q[1], q[2], out[0], out[1], out[2]);
}

TEST(OcclusionRegion, HoldsEveryPositionWhoseCornerCanReachTheCuboid) {
  std::mt19937 rng(test_seed() + 41);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 0.003;
  int one_sided = 0, straddling = 0;
  for (int trial = 0; trial < 24; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    grasp_detail::Setup st{};
    random_rotation(rng, st.R);
    // Samples near the world origin (boxes straddling its planes) and far
    // from it on either side of each plane.
    const double spread = trial % 3 == 0 ? 0.02 : 0.8;
    for (int k = 0; k < 3; ++k) st.s[k] = spread * u(rng);
    st.x0 = -0.01 + 0.01 * u(rng);
    st.x1 = 0.06 + 0.01 * u(rng);
    st.y0 = -0.05 + 0.01 * u(rng);
    st.y1 = 0.05 + 0.01 * u(rng);
    st.z0 = -0.01 - 0.005 * std::fabs(u(rng));
    st.z1 = 0.01 + 0.005 * std::fabs(u(rng));
    const double lo[3] = {st.x0, st.y0, st.z0}, hi[3] = {st.x1, st.y1, st.z1};
    double reach[3], elo[3], ehi[3], sym_lo[3], sym_hi[3];
    for (int a = 0; a < 3; ++a) reach[a] = 0.002 * std::fabs(u(rng)) + 1e-7;
    grasp_detail::occlusion_mark_region(st, h, reach, elo, ehi);
    // The symmetric margin (each side grown by the largest |q_a - c_a|).
    for (int a = 0; a < 3; ++a) {
      const double g = h * (std::fabs(st.R[a][0]) + std::fabs(st.R[a][1]) + std::fabs(st.R[a][2]));
      sym_lo[a] = lo[a] - reach[a] - 1e-5 - g;
      sym_hi[a] = hi[a] + reach[a] + 1e-5 + g;
      EXPECT_GE(elo[a], sym_lo[a] - 1e-15) << "axis " << a;
      EXPECT_LE(ehi[a], sym_hi[a] + 1e-15) << "axis " << a;
    }
    Eigen::Vector3d wlo, whi;
    st.world_box(sym_lo, sym_hi, wlo, whi);
    bool straddles = false;
    for (int b = 0; b < 3; ++b) straddles = straddles || (wlo[b] < 0 && whi[b] >= 0);
    (straddles ? straddling : one_sided)++;
    if (!straddles) {
      // No world axis straddles 0: each hand axis grows by h sum_b |R_ab| in
      // all instead of twice that.
      for (int a = 0; a < 3; ++a) {
        const double g =
            h * (std::fabs(st.R[a][0]) + std::fabs(st.R[a][1]) + std::fabs(st.R[a][2]));
        EXPECT_NEAR((ehi[a] - elo[a]) - (hi[a] - lo[a]), g + 2 * (reach[a] + 1e-5), 1e-12);
      }
    }
    // Every lattice corner of the symmetric box's world AABB that lies
    // within reach of the cuboid, and the extreme positions of its voxel
    // (trunc toward zero: [c, c + h) above 0, (c - h, c] below, (-h, h) at
    // 0): all inside [elo, ehi], at least 5 um inside.
    int lat[3], top[3];
    for (int b = 0; b < 3; ++b) {
      lat[b] = static_cast<int>(std::floor(wlo[b] / h)) - 1;
      top[b] = static_cast<int>(std::floor(whi[b] / h)) + 1;
    }
    int checked = 0;
    for (int gz = lat[2]; gz <= top[2]; ++gz)
      for (int gy = lat[1]; gy <= top[1]; ++gy)
        for (int gx = lat[0]; gx <= top[0]; ++gx) {
          const int g[3] = {gx, gy, gz};
          const double c[3] = {gx * h, gy * h, gz * h};
          double ch[3];
          to_hand(st, c, ch);
          bool reaches = true;
          for (int a = 0; a < 3; ++a)
            reaches = reaches && ch[a] >= lo[a] - reach[a] && ch[a] <= hi[a] + reach[a];
          if (!reaches) continue;
          // Just inside the voxel's ends (its positions reach them).
          const double e = h * (1 - 1e-9), e0 = h * 1e-9;
          for (int v = 0; v < 8; ++v) {
            double q[3];
            for (int b = 0; b < 3; ++b) {
              const bool far = (v >> b) & 1;
              const double off = g[b] > 0   ? (far ? e : e0)
                                 : g[b] < 0 ? (far ? -e : -e0)
                                            : (far ? e : -e);
              q[b] = c[b] + off;
              ASSERT_EQ(static_cast<int>(q[b] * (1 / h)), g[b])
                  << "the test's position left its voxel";
            }
            double qh[3];
            to_hand(st, q, qh);
            for (int a = 0; a < 3; ++a) {
              ASSERT_GE(qh[a], elo[a] + 5e-6)
                  << "axis " << a << " corner " << gx << " " << gy << " " << gz << " vertex " << v;
              ASSERT_LE(qh[a], ehi[a] - 5e-6)
                  << "axis " << a << " corner " << gx << " " << gy << " " << gz << " vertex " << v;
            }
          }
          ++checked;
        }
    EXPECT_GT(checked, 1000) << "the test should reach many corners";
  }
  EXPECT_GT(one_sided, 4);
  EXPECT_GT(straddling, 4);
}

// The synthetic scene (camera frame, table at z = 0.6) moved into each world
// octant, so that the margins are one-sided with either sign: the fast
// encoder's occlusion channels still agree with the twin's (which marks
// every step of every ray).
TEST(OcclusionRegion, ScenesInEveryOctantMatchTheTwin) {
  SCOPED_TRACE("seed " + std::to_string(test_seed()));
  const SyntheticScene base = synthetic_scene(4000, 2, test_seed() + 11);
  const GraspImageEncoder enc(GraspImageKind::Gpd15);
  size_t nonzero = 0;
  for (int octant = 0; octant < 8; ++octant) {
    SCOPED_TRACE("octant " + std::to_string(octant));
    const Eigen::Vector3f shift((octant & 1) ? 0.9f : -0.9f, (octant & 2) ? 1.3f : -1.3f,
                                (octant & 4) ? 0.4f : -1.7f);
    SyntheticScene s = base;
    s.points.colwise() += shift;
    std::vector<HandFrame> frames = synthetic_frames(s, 3, test_seed() + 12 + octant);
    // The camera moves with the scene.
    EncoderCloud cloud(s.points, s.normals, {shift.cast<double>()});
    Tensor batch({static_cast<int>(frames.size()), 15, 60, 60});
    std::vector<cv::Mat> fast;
    enc.encode(cloud, frames, batch, 1, &fast);
    reference::Cloud rc{s.points, s.normals};
    rc.cameras = {shift.cast<double>()};
    std::vector<cv::Mat> twin;
    for (const HandFrame& f : frames)
      twin.push_back(reference::grasp_image(GraspImageKind::Gpd15, rc, f));
    const auto d = diff_channels(fast, twin);
    for (int ch : {4, 9, 14}) {
      SCOPED_TRACE("channel " + std::to_string(ch));
      nonzero += d[ch].nonzero_b;
      EXPECT_GE(d[ch].equal_fraction(), 0.999);
      EXPECT_LE(d[ch].max_abs, 1);
    }
  }
  EXPECT_GT(nonzero, 1000u) << "the scenes should give non-trivial occlusion images";
}

}  // namespace
}  // namespace dome::test
