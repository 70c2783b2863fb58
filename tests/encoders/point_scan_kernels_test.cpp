// The point-scan kernel on every instruction set against a scalar model of
// its contract (one point at a time): the same Fast events (point, weight,
// key, projection cells, weighted height values to the bit), Exact events
// (point, squared distance), neighbours and closing count, in the same
// order, on random clouds with random weights and input indices, random hand
// frames, 1 or 3 projections, with and without heights and neighbours, calls
// of several ranges of odd lengths and offsets, some points on cell borders
// and faces (the exact path) and some outside the radius or the box.
#include "dome/encoders/point_scan_kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace dome::test {
namespace {

using grasp_detail::ScanEvents;
using grasp_detail::ScanSetup;

struct Fast {
  uint32_t index, weight;
  uint64_t key;
  int32_t cell[3];
  double height[3];
};

struct Events {
  std::vector<Fast> fast;
  std::vector<std::pair<uint32_t, float>> exact;
  std::vector<uint32_t> neighbours;
  uint64_t closing = 0;
};

// One lane of the original loop, in scalar float (no contraction on x86-64
// baseline: there is no FMA instruction).
struct Lane {
  bool in_b, near, inside, closing;
  float d2, a[3];
  int32_t cell[3];
};

Lane lane(const ScanSetup& s, uint32_t i) {
  Lane L{};
  const float dx = s.x[i] - s.s[0], dy = s.y[i] - s.s[1], dz = s.z[i] - s.s[2];
  L.d2 = dx * dx + dy * dy + dz * dz;
  L.in_b = L.d2 < s.r2;
  float hv[3];
  for (int k = 0; k < 3; ++k) {
    hv[k] = s.R[k][0] * dx + s.R[k][1] * dy + s.R[k][2] * dz;
    L.in_b = L.in_b && hv[k] > s.blo[k] && hv[k] < s.bhi[k];
  }
  L.inside = L.closing = L.in_b;
  bool border = false;
  for (int k = 0; k < 3; ++k) {
    const float a = hv[k] - s.lo[k], b = s.hi[k] - hv[k];
    const float ca = hv[k] - s.clo[k], cb = s.chi[k] - hv[k];
    L.near = L.near || std::fabs(a) < 1e-6f || std::fabs(b) < 1e-6f || std::fabs(ca) < 1e-6f ||
             std::fabs(cb) < 1e-6f;
    L.inside = L.inside && a > 0 && b > 0;
    L.closing = L.closing && ca > 0 && cb > 0;
    if (k < (s.projections == 3 ? 3 : 2)) {
      const float f = a * s.k[k];
      L.cell[k] = static_cast<int32_t>(f);
      const float fr = f - static_cast<float>(L.cell[k]);
      border = border || fr < 2e-4f || fr > 1.f - 2e-4f;
    }
    L.a[k] = a;
  }
  // A cell border within float rounding matters for points inside the cuboid.
  L.near = L.near || (L.inside && border);
  return L;
}

// The contract, one point at a time.
void model(const ScanSetup& s, uint32_t begin, uint32_t end, Events& ev) {
  const int S = s.size, axes = s.projections == 3 ? 3 : 2;
  const int value_axis[3] = {2, 0, 1};
  for (uint32_t i = begin; i < end; ++i) {
    const Lane L = lane(s, i);
    if (s.neighbours && L.d2 < s.r2) ev.neighbours.push_back(i);
    if (!L.in_b) continue;
    if (L.near) {
      ev.exact.push_back({i, L.d2});
      continue;
    }
    ev.closing += L.closing;
    if (!L.inside) continue;
    Fast f{i, s.weight[i], 0, {0, 0, 0}, {0, 0, 0}};
    uint32_t bits;
    std::memcpy(&bits, &L.d2, sizeof bits);
    f.key = uint64_t{1} << 63 | static_cast<uint64_t>(bits) << 32 | s.input_index[i];
    int c[3] = {0, 0, 0};
    for (int k = 0; k < axes; ++k) c[k] = std::min(L.cell[k], S - 1);
    f.cell[0] = (S - 1 - c[0]) * S + c[1];
    if (s.projections == 3) {
      f.cell[1] = (S - 1 - c[2]) * S + c[1];
      f.cell[2] = (S - 1 - c[2]) * S + c[0];
    }
    if (s.heights)
      for (int p = 0; p < s.projections; ++p) {
        const int a = value_axis[p];
        f.height[p] = double(f.weight) * (double(L.a[a]) * s.iu[a]);
      }
    ev.fast.push_back(f);
  }
}

TEST(PointScanKernels, SameEventsAsTheScalarModelOnEveryIsa) {
  std::mt19937 rng(test_seed() + 11);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  size_t fast = 0, exact = 0, neighbours = 0, spans = 0;
  for (int trial = 0; trial < 80; ++trial) {
    // A hand frame: a random rotation (every fourth trial the identity, so
    // that grid points fall exactly on cell borders and faces).
    ScanSetup s{};
    float R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    if (trial % 4) {
      float q[4], n = 0;
      for (float& v : q) n += (v = U(rng)) * v;
      n = std::sqrt(n);
      for (float& v : q) v /= n;
      const float w = q[0], x = q[1], y = q[2], z = q[3];
      const float M[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                             {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                             {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[r][c] = M[r][c];
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.R[r][c] = R[r][c];
    for (int k = 0; k < 3; ++k) s.s[k] = 0.1f * U(rng);
    // GPD-like boxes: cuboid depth 0.06 x width 0.06 x height +-0.02, 60 cells.
    const float bottom = -0.02f + 0.005f * static_cast<float>(rng() % 3);
    s.lo[0] = bottom, s.hi[0] = bottom + 0.06f;
    s.lo[1] = -0.03f, s.hi[1] = 0.03f;
    s.lo[2] = -0.02f, s.hi[2] = 0.02f;
    s.clo[0] = bottom, s.chi[0] = bottom + 0.05f;
    s.clo[1] = -0.0175f, s.chi[1] = 0.0175f;
    s.clo[2] = -0.0125f, s.chi[2] = 0.0125f;
    for (int k = 0; k < 3; ++k) {
      s.blo[k] = std::fmin(s.lo[k], s.clo[k]) - 1e-5f;
      s.bhi[k] = std::fmax(s.hi[k], s.chi[k]) + 1e-5f;
      s.k[k] = 60.f / (s.hi[k] - s.lo[k]);
    }
    s.r2 = 0.07f * 0.07f;
    s.size = 60;
    for (int k = 0; k < 3; ++k) s.iu[k] = 1.0 / (double(s.hi[k]) - double(s.lo[k]));
    s.projections = trial % 2 ? 3 : 1;
    s.heights = trial % 3 != 0;
    s.neighbours = trial % 5 < 2;
    // The cloud: around the sample, some on the 1 mm grid (cell borders when
    // the frame is the identity), some far outside.
    const int npts = 50 + static_cast<int>(rng() % 700);
    std::vector<float> x(npts), y(npts), z(npts);
    for (int i = 0; i < npts; ++i) {
      float p[3];
      for (int k = 0; k < 3; ++k) p[k] = 0.06f * U(rng);
      if (rng() % 3 == 0)
        for (float& v : p) v = std::round(v * 1000.f) / 1000.f;
      if (rng() % 10 == 0) p[0] += 0.5f;
      x[i] = s.s[0] + p[0];
      y[i] = s.s[1] + p[1];
      z[i] = s.s[2] + p[2];
    }
    // Weights (multiplicities) and input indices (a permutation).
    std::vector<uint32_t> weight(npts), input(npts);
    for (int i = 0; i < npts; ++i) {
      weight[i] = rng() % 4 == 0 ? 1 + static_cast<uint32_t>(rng() % 5) : 1;
      input[i] = static_cast<uint32_t>(i);
    }
    std::shuffle(input.begin(), input.end(), rng);
    s.x = x.data();
    s.y = y.data();
    s.z = z.data();
    s.weight = weight.data();
    s.input_index = input.data();
    // Calls of several ranges of random lengths and offsets.
    uint32_t begin = static_cast<uint32_t>(rng() % 5);
    while (begin < static_cast<uint32_t>(npts)) {
      std::vector<grasp_detail::ScanRange> ranges;
      Events want;
      uint32_t total = 0;
      const int nr = 1 + static_cast<int>(rng() % 4);
      for (int q = 0; q < nr && begin < static_cast<uint32_t>(npts); ++q) {
        const uint32_t end =
            std::min<uint32_t>(npts, begin + 1 + static_cast<uint32_t>(rng() % 90));
        ranges.push_back({begin, end});
        model(s, begin, end, want);
        total += end - begin;
        begin = end + static_cast<uint32_t>(rng() % 3);
      }
      for (Isa isa : isas) {
        const auto& kern = grasp_detail::point_scan_kernels(isa);
        const size_t cap = total + 16;
        std::vector<uint32_t> index(cap), w(cap), ex(cap), nb(cap);
        std::vector<int32_t> c0(cap), c1(cap), c2(cap);
        std::vector<uint64_t> key(cap);
        std::vector<double> h0(cap), h1(cap), h2(cap);
        std::vector<float> exd2(cap);
        ScanEvents out{};
        out.index = index.data();
        out.cell[0] = c0.data();
        out.cell[1] = c1.data();
        out.cell[2] = c2.data();
        out.key = key.data();
        out.weight = w.data();
        out.height[0] = h0.data();
        out.height[1] = h1.data();
        out.height[2] = h2.data();
        out.exact = ex.data();
        out.exact_d2 = exd2.data();
        out.neighbour = nb.data();
        const grasp_detail::ScanCounts r =
            kern.scan(s, ranges.data(), static_cast<int>(ranges.size()), out);
        const std::string at = std::string(isa_name(isa)) + " trial " + std::to_string(trial);
        ASSERT_EQ(r.fast, static_cast<int>(want.fast.size())) << at;
        ASSERT_EQ(r.exact, static_cast<int>(want.exact.size())) << at;
        ASSERT_EQ(r.closing, want.closing) << at;
        ASSERT_EQ(r.neighbours, static_cast<int>(want.neighbours.size())) << at;
        for (int j = 0; j < r.fast; ++j) {
          const Fast& f = want.fast[j];
          ASSERT_EQ(index[j], f.index) << at << " event " << j;
          ASSERT_EQ(w[j], f.weight) << at << " event " << j;
          ASSERT_EQ(key[j], f.key) << at << " event " << j;
          ASSERT_EQ(c0[j], f.cell[0]) << at << " event " << j;
          if (s.projections == 3) {
            ASSERT_EQ(c1[j], f.cell[1]) << at << " event " << j;
            ASSERT_EQ(c2[j], f.cell[2]) << at << " event " << j;
          }
          if (s.heights) {
            // Bit-identical doubles.
            ASSERT_EQ(0, std::memcmp(&h0[j], &f.height[0], sizeof(double))) << at << " " << j;
            if (s.projections == 3) {
              ASSERT_EQ(0, std::memcmp(&h1[j], &f.height[1], sizeof(double))) << at << " " << j;
              ASSERT_EQ(0, std::memcmp(&h2[j], &f.height[2], sizeof(double))) << at << " " << j;
            }
          }
        }
        for (int j = 0; j < r.exact; ++j) {
          ASSERT_EQ(ex[j], want.exact[j].first) << at << " exact " << j;
          ASSERT_EQ(exd2[j], want.exact[j].second) << at << " exact " << j;
        }
        for (int j = 0; j < r.neighbours; ++j) ASSERT_EQ(nb[j], want.neighbours[j]) << at;
      }
      fast += want.fast.size();
      exact += want.exact.size();
      neighbours += want.neighbours.size();
      ++spans;
    }
  }
  // The data exercised both paths.
  EXPECT_GT(fast, 1000u);
  EXPECT_GT(exact, 100u);
  EXPECT_GT(neighbours, 1000u);
  EXPECT_GT(spans, 100u);
}

}  // namespace
}  // namespace dome::test
