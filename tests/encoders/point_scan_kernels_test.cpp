// The point-scan kernel on every instruction set against a scalar model of
// its contract (the encoder's original 4-lane loop, one lane at a time): the
// same events (kind, point, squared distance, cells, heights) in the same
// order and the same closing count, on random clouds and hand frames, spans
// of odd lengths and offsets, some points on cell borders and faces (the
// exact path) and some outside the radius or the box.
#include "dome/encoders/point_scan_kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "test_util.hpp"

namespace dome::test {
namespace {

using grasp_detail::kScanExact;
using grasp_detail::kScanFast;
using grasp_detail::ScanEvents;
using grasp_detail::ScanSetup;

struct Event {
  uint32_t index;
  int kind;
  float d2;
  int32_t c[3];
  float h[3];
  bool operator==(const Event& o) const {
    if (index != o.index || kind != o.kind || d2 != o.d2) return false;
    if (kind == kScanExact) return true;
    for (int k = 0; k < 3; ++k)
      if (c[k] != o.c[k] || h[k] != o.h[k]) return false;
    return true;
  }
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
  for (int k = 0; k < 3; ++k) {
    const float a = hv[k] - s.lo[k], b = s.hi[k] - hv[k];
    const float ca = hv[k] - s.clo[k], cb = s.chi[k] - hv[k];
    L.near = L.near || std::fabs(a) < 1e-6f || std::fabs(b) < 1e-6f || std::fabs(ca) < 1e-6f ||
             std::fabs(cb) < 1e-6f;
    L.inside = L.inside && a > 0 && b > 0;
    L.closing = L.closing && ca > 0 && cb > 0;
    if (k < s.cell_axes) {
      const float f = a * s.k[k];
      L.cell[k] = static_cast<int32_t>(f);
      const float fr = f - static_cast<float>(L.cell[k]);
      L.near = L.near || (L.inside && (fr < 2e-4f || fr > 1.f - 2e-4f));
    }
    L.a[k] = a;
  }
  return L;
}

std::vector<Event> model(const ScanSetup& s, uint32_t begin, uint32_t end, uint32_t tail,
                         uint64_t& closing) {
  std::vector<Event> ev;
  auto emit = [&](uint32_t i, const Lane& L, int kind) {
    Event e{i, kind, L.d2, {0, 0, 0}, {0, 0, 0}};
    if (kind == kScanFast)
      for (int k = 0; k < 3; ++k) {
        e.c[k] = k < s.cell_axes ? L.cell[k] : 0;
        e.h[k] = L.a[k];
      }
    ev.push_back(e);
  };
  for (uint32_t g = begin; g < end && g < tail; g += 4) {
    Lane L[4];
    for (int l = 0; l < 4; ++l) L[l] = lane(s, g + l);
    for (int l = 0; l < 4; ++l)
      if (L[l].in_b && L[l].near) emit(g + l, L[l], kScanExact);
    for (int l = 0; l < 4; ++l)
      if (L[l].in_b && !L[l].near) {
        if (L[l].inside) emit(g + l, L[l], kScanFast);
        closing += L[l].closing;
      }
  }
  for (uint32_t i = begin > tail ? begin : tail; i < end; ++i) {
    const Lane L = lane(s, i);
    if (L.in_b) emit(i, L, kScanExact);
  }
  return ev;
}

TEST(PointScanKernels, SameEventsAsTheScalarModelOnEveryIsa) {
  std::mt19937 rng(test_seed() + 11);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  size_t fast = 0, exact = 0, spans = 0;
  for (int trial = 0; trial < 40; ++trial) {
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
    s.cell_axes = trial % 2 ? 3 : 2;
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
    s.x = x.data();
    s.y = y.data();
    s.z = z.data();
    // Spans of random lengths, split into calls at multiples of four.
    uint32_t begin = static_cast<uint32_t>(rng() % 5);
    while (begin < static_cast<uint32_t>(npts)) {
      const uint32_t end = std::min<uint32_t>(npts, begin + 1 + static_cast<uint32_t>(rng() % 90));
      const uint32_t tail = begin + ((end - begin) & ~3u);
      const uint32_t split = begin + 4 * static_cast<uint32_t>(rng() % ((end - begin) / 4 + 1));
      uint64_t want_closing = 0;
      std::vector<Event> want = model(s, begin, split, tail, want_closing);
      {
        const auto more = model(s, split, end, tail, want_closing);
        want.insert(want.end(), more.begin(), more.end());
      }
      for (Isa isa : isas) {
        const auto& kern = grasp_detail::point_scan_kernels(isa);
        const size_t cap = end - begin + 16;
        std::vector<uint32_t> index(cap);
        std::vector<uint8_t> kind(cap);
        std::vector<float> d2(cap), h0(cap), h1(cap), h2(cap);
        std::vector<int32_t> c0(cap), c1(cap), c2(cap);
        std::vector<Event> got;
        uint64_t closing = 0;
        // The span as one or two ranges of one call (split at a multiple of four).
        std::vector<grasp_detail::ScanRange> ranges;
        for (auto [b, e] : {std::pair<uint32_t, uint32_t>{begin, split}, {split, end}})
          if (b < e) ranges.push_back({b, e, tail});
        const ScanEvents out{index.data(),
                             kind.data(),
                             d2.data(),
                             {c0.data(), c1.data(), c2.data()},
                             {h0.data(), h1.data(), h2.data()}};
        const int n = kern.scan(s, ranges.data(), static_cast<int>(ranges.size()), out, closing);
        for (int j = 0; j < n; ++j)
          got.push_back(
              Event{index[j], kind[j], d2[j], {c0[j], c1[j], c2[j]}, {h0[j], h1[j], h2[j]}});
        ASSERT_EQ(got.size(), want.size()) << isa_name(isa) << " trial " << trial;
        for (size_t j = 0; j < got.size(); ++j)
          ASSERT_TRUE(got[j] == want[j]) << isa_name(isa) << " trial " << trial << " event " << j
                                         << " point " << want[j].index;
        ASSERT_EQ(closing, want_closing) << isa_name(isa) << " trial " << trial;
      }
      for (const Event& e : want) (e.kind == kScanFast ? fast : exact) += 1;
      ++spans;
      begin = end + static_cast<uint32_t>(rng() % 3);
    }
  }
  // The data exercised both paths.
  EXPECT_GT(fast, 1000u);
  EXPECT_GT(exact, 100u);
  EXPECT_GT(spans, 200u);
}

}  // namespace
}  // namespace dome::test
