// image_ops::dilate_scale on every instruction set against its plain
// definition (OpenCV's dilate with a 3x3 rectangle, normalize NORM_MINMAX to
// 0..1 in float, convertTo 8 bits x 255), on random planes of odd sizes with
// random boxes, one or several planes scaled jointly, with and without the
// known maximum, into 64-byte aligned outputs (the kernels' streaming-store
// path when size * size is a multiple of 16) and into misaligned ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "dome/encoders/image_ops.hpp"
#include "test_util.hpp"

namespace dome::test {
namespace {

// The plain definition, jointly over the planes: dilate each, min-max over
// all of them, then scale.
std::vector<std::vector<float>> reference(const std::vector<std::vector<float>>& padded, int size) {
  const int p = size + 2;
  std::vector<cv::Mat> dil;
  double lo = 1e300, hi = -1e300;
  for (const auto& pl : padded) {
    cv::Mat img(size, size, CV_32FC1);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) img.at<float>(r, c) = pl[(r + 1) * p + c + 1];
    cv::Mat d;
    cv::dilate(img, d, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    double a, b;
    cv::minMaxLoc(d, &a, &b);
    lo = std::min(lo, a);
    hi = std::max(hi, b);
    dil.push_back(d);
  }
  std::vector<std::vector<float>> out;
  for (const cv::Mat& d : dil) {
    // cv::normalize's arithmetic: scale and shift in double, applied in float.
    const double scale = hi - lo > DBL_EPSILON ? 1.0 / (hi - lo) : 0.0, shift = -lo * scale;
    cv::Mat n, u;
    d.convertTo(n, CV_32F, scale, shift);
    n.convertTo(u, CV_8U, 255.0);
    std::vector<float> v(static_cast<size_t>(size) * size);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) v[r * size + c] = u.at<uint8_t>(r, c);
    out.push_back(v);
  }
  return out;
}

TEST(ImageOpsKernels, DilateScaleMatchesDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 7);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  int compared = 0;
  for (int trial = 0; trial < 90; ++trial) {
    // Odd and even sizes 5..64; every third trial a multiple of 4 (streamable).
    const int size =
        trial % 3 == 2 ? 4 * (2 + static_cast<int>(rng() % 15)) : 5 + static_cast<int>(rng() % 60);
    const int count = 1 + static_cast<int>(rng() % 3);
    const int p = size + 2;
    // A box of non-zero pixels (sometimes the whole image, sometimes one pixel).
    int r0 = static_cast<int>(rng() % size), c0 = static_cast<int>(rng() % size);
    int r1 = r0 + static_cast<int>(rng() % (size - r0)),
        c1 = c0 + static_cast<int>(rng() % (size - c0));
    if (trial % 10 == 0) r0 = c0 = 0, r1 = c1 = size - 1;
    if (trial % 10 == 1) r1 = r0, c1 = c0;
    std::vector<std::vector<float>> planes(count, std::vector<float>(p * p, 0.f));
    float top = 0;
    for (auto& pl : planes)
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c)
          if (rng() % 4) {
            // Values on a coarse grid sometimes (ties), else continuous.
            const float v = trial % 3 ? std::uniform_real_distribution<float>(0, 1)(rng)
                                      : static_cast<float>(rng() % 8) / 7.f;
            pl[(r + 1) * p + c + 1] = v;
            top = std::max(top, v);
          }
    const auto want = reference(planes, size);
    const image_ops::Box box{r0, r1, c0, c1};
    std::vector<const float*> in;
    for (const auto& pl : planes) in.push_back(pl.data());
    for (Isa isa : isas)
      for (float known : {-1.f, top})
        for (int misalign : {0, 1}) {
          // One buffer: planes at 64-byte aligned offsets (plus one float
          // when misaligned), pre-filled with garbage.
          const size_t stride = (static_cast<size_t>(size) * size + 15) / 16 * 16 + 16;
          std::vector<float> buf(count * stride + 32, -7.f);
          float* base = buf.data();
          while (reinterpret_cast<uintptr_t>(base) % 64) ++base;
          std::vector<float*> out;
          for (int k = 0; k < count; ++k) out.push_back(base + k * stride + misalign);
          image_ops::image_kernels(isa).dilate_scale(in.data(), count, size, box, out.data(),
                                                     known);
          for (int k = 0; k < count; ++k) {
            const std::vector<float> got(out[k], out[k] + size * size);
            ASSERT_EQ(got, want[k])
                << isa_name(isa) << " trial " << trial << " size " << size << " plane " << k
                << " known max " << known << " misaligned " << misalign;
            ++compared;
          }
        }
  }
  EXPECT_GT(compared, 100);
}

// A random touched box of a size x size image; every tenth trial the whole
// image (which the 8-bit path refuses), one cell, or all but two columns.
image_ops::Box random_box(std::mt19937& rng, int size, int trial) {
  int r0 = static_cast<int>(rng() % size), c0 = static_cast<int>(rng() % size);
  int r1 = r0 + static_cast<int>(rng() % (size - r0)),
      c1 = c0 + static_cast<int>(rng() % (size - c0));
  if (trial % 10 == 0) r0 = c0 = 0, r1 = c1 = size - 1;
  if (trial % 10 == 1) r1 = r0, c1 = c0;
  if (trial % 10 == 2) r0 = 0, r1 = size - 1, c0 = 2, c1 = size - 1;
  return {r0, r1, c0, c1};
}

// The 8-bit path (one plane) against the same definition wherever it
// applies, on every ISA: the bytes equal the float path's values, and the
// input planes are left all zero.
TEST(ImageOpsKernels, DilateScaleU8MatchesDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 11);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  int compared = 0, refused = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int size = 5 + static_cast<int>(rng() % (image_ops::kMaxU8Size - 4));
    const int p = size + 2;
    const image_ops::Box box = random_box(rng, size, trial);
    const int r0 = box.r0, r1 = box.r1, c0 = box.c0, c1 = box.c1;
    if (!image_ops::u8_applies(size, box)) {
      ++refused;
      continue;
    }
    std::vector<float> plane(p * p, 0.f);
    float top = 0;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        if (rng() % 4) {
          const float v = trial % 3 ? std::uniform_real_distribution<float>(0, 1)(rng)
                                    : static_cast<float>(rng() % 8) / 7.f;
          plane[(r + 1) * p + c + 1] = v;
          top = std::max(top, v);
        }
    const std::vector<float> want = reference({plane}, size)[0];
    for (Isa isa : isas) {
      const image_ops::ImageKernels& k = image_ops::image_kernels(isa);
      std::vector<float> in = plane;
      std::vector<uint8_t> plane8(image_ops::kU8PlaneBytes, 0), out(size * size + 64, 99);
      k.dilate_scale_u8(in.data(), size, box, top, plane8.data(), out.data());
      for (int i = 0; i < size * size; ++i)
        ASSERT_EQ(static_cast<float>(out[i]), want[i])
            << isa_name(isa) << " trial " << trial << " size " << size << " pixel " << i;
      ASSERT_EQ(std::count(in.begin(), in.end(), 0.f), static_cast<long>(in.size()))
          << isa_name(isa) << " trial " << trial << ": input not cleared";
      ASSERT_EQ(std::count(plane8.begin(), plane8.end(), 0), static_cast<long>(plane8.size()));
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(refused, 10);
}

// The occlusion planes' byte path: cell means (+inf = empty) scaled to bytes
// and dilated give the definition applied to the plane max(top - mean, 0),
// for widths below and above a vector, and leave the 8-bit plane zero.
TEST(ImageOpsKernels, MeansScaleU8MatchesDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 37);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  int compared = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int size = 5 + static_cast<int>(rng() % (image_ops::kMaxU8Size - 4));
    const int p = size + 2;
    const image_ops::Box box = random_box(rng, size, trial);
    const int r0 = box.r0, r1 = box.r1, c0 = box.c0, c1 = box.c1;
    if (!image_ops::u8_applies(size, box)) continue;
    const int w = c1 - c0 + 1;
    std::vector<float> mean(static_cast<size_t>(r1 - r0 + 1) * size, 1e9f);
    float top = 0, low = std::numeric_limits<float>::infinity();
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        float& m = mean[(r - r0) * size + c - c0];
        m = rng() % 4 ? (trial % 3 ? std::uniform_real_distribution<float>(0, 1)(rng)
                                   : static_cast<float>(rng() % 8) / 7.f)
                      : std::numeric_limits<float>::infinity();
        if (m <= 1.f) top = std::max(top, m), low = std::min(low, m);
      }
    const float largest = low <= 1.f ? top - low : 0.f;
    std::vector<float> plane(p * p, 0.f);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const float m = mean[(r - r0) * size + c - c0];
        plane[(r + 1) * p + c + 1] = m <= 1.f ? top - m : 0.f;
      }
    const std::vector<float> want = reference({plane}, size)[0];
    for (Isa isa : isas) {
      std::vector<uint8_t> plane8(image_ops::kU8PlaneBytes, 0), out(size * size + 64, 99);
      image_ops::image_kernels(isa).means_scale_u8(mean.data(), size, box, top, largest,
                                                   plane8.data(), out.data());
      for (int i = 0; i < size * size; ++i)
        ASSERT_EQ(static_cast<float>(out[i]), want[i])
            << isa_name(isa) << " trial " << trial << " size " << size << " width " << w
            << " pixel " << i;
      ASSERT_EQ(std::count(plane8.begin(), plane8.end(), 0), static_cast<long>(plane8.size()));
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

// Up to four channels packed in 32-bit pixels: their cells scaled as a list,
// placed, dilated and unpacked give each channel's definition, and the
// packed plane is left all zero.
TEST(ImageOpsKernels, PackedChannelsMatchDefinitionOnEveryIsa) {
  std::mt19937 rng(test_seed() + 19);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  int compared = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int size = 5 + static_cast<int>(rng() % (image_ops::kMaxU8Size - 4));
    const int p = size + 2, count = 1 + static_cast<int>(rng() % 4);
    const int r0 = static_cast<int>(rng() % size), c0 = static_cast<int>(rng() % size);
    const int r1 = r0 + static_cast<int>(rng() % (size - r0)),
              c1 = c0 + static_cast<int>(rng() % (size - c0));
    const image_ops::Box box{r0, r1, c0, c1};
    if (!image_ops::u8_applies(size, box)) continue;
    // The cells as a list (about 3 in 4 of the box), a value per channel.
    std::vector<int> at;
    std::vector<std::vector<float>> values(count);
    std::vector<std::vector<float>> planes(count, std::vector<float>(p * p, 0.f));
    float top[4] = {0, 0, 0, 0};
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        if (rng() % 4 == 0) continue;
        at.push_back((r + 1) * 64 + c + 1);
        for (int k = 0; k < count; ++k) {
          const float v = trial % 3 ? std::uniform_real_distribution<float>(0, 1)(rng)
                                    : static_cast<float>(rng() % 8) / 7.f;
          values[k].push_back(v);
          planes[k][(r + 1) * p + c + 1] = v;
          top[k] = std::max(top[k], v);
        }
      }
    const int n = static_cast<int>(at.size());
    if (n == 0) continue;
    std::vector<const float*> v;
    for (const auto& x : values) v.push_back(x.data());
    for (Isa isa : isas) {
      const image_ops::ImageKernels& k = image_ops::image_kernels(isa);
      std::vector<uint32_t> packed(n), plane(image_ops::kPackedPlaneWords, 0),
          img(size * size + 16, 0xdeadbeef);
      k.scale_pack(v.data(), top, count, n, packed.data());
      for (int t = 0; t < n; ++t) plane[at[t]] = packed[t];
      k.dilate_packed(plane.data(), size, box, img.data());
      ASSERT_EQ(std::count(plane.begin(), plane.end(), 0u), static_cast<long>(plane.size()));
      std::vector<std::vector<float>> got(count, std::vector<float>(size * size + 16, -1.f));
      std::vector<float*> dst;
      for (auto& g : got) dst.push_back(g.data());
      k.unpack_to_float(img.data(), size * size, count, dst.data());
      for (int ch = 0; ch < count; ++ch) {
        const std::vector<float> want = reference({planes[ch]}, size)[0];
        for (int i = 0; i < size * size; ++i)
          ASSERT_EQ(got[ch][i], want[i]) << isa_name(isa) << " trial " << trial << " channel " << ch
                                         << " of " << count << " pixel " << i;
        ASSERT_EQ(got[ch][size * size], -1.f) << "wrote past the end";
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(ImageOps, UntouchedNeighbourhoodMatchesBruteForce) {
  std::mt19937 rng(test_seed() + 29);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int size = 5 + static_cast<int>(rng() % (image_ops::kMaxU8Size - 4));
    // From sparse to full: every cell touched with probability q.
    const double q = (trial % 20) / 19.0;
    std::vector<uint8_t> touched(size * size);
    std::vector<int32_t> pos;
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c)
        if (std::uniform_real_distribution<double>(0, 1)(rng) < q) {
          touched[r * size + c] = 1;
          pos.push_back((r + 1) * 64 + c + 1);
        }
    bool want = false;
    for (int r = 0; r < size && !want; ++r)
      for (int c = 0; c < size && !want; ++c) {
        bool any = false;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int y = r + dr, x = c + dc;
            if (y >= 0 && y < size && x >= 0 && x < size) any |= touched[y * size + x] != 0;
          }
        want = !any;
      }
    ASSERT_EQ(
        image_ops::has_untouched_neighbourhood(pos.data(), static_cast<int>(pos.size()), size),
        want)
        << "trial " << trial << " size " << size << " q " << q;
    (want ? yes : no)++;
  }
  EXPECT_GT(yes, 50);
  EXPECT_GT(no, 50);
}

// The float-plane question (occlusion planes): exactly the pixels whose 3x3
// neighbourhood holds only zeros, on every ISA, for sizes below and above a
// vector's width.
TEST(ImageOpsKernels, ZeroNeighbourhoodMatchesBruteForceOnEveryIsa) {
  std::mt19937 rng(test_seed() + 31);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int size = 1 + static_cast<int>(rng() % image_ops::kMaxU8Size);
    const int p = size + 2;
    const double q = (trial % 20) / 19.0;  // from empty to full
    // Exactly the padded plane, so that a read past it would be caught by
    // the sanitizers.
    std::vector<float> plane(static_cast<size_t>(p) * p, 0.f);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c)
        if (std::uniform_real_distribution<double>(0, 1)(rng) < q)
          plane[(r + 1) * p + c + 1] = (rng() % 3 == 0) ? 1e-30f : float(rng() % 1000) + 0.5f;
    bool want = false;
    for (int r = 1; r <= size && !want; ++r)
      for (int c = 1; c <= size && !want; ++c) {
        bool any = false;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) any |= plane[(r + dr) * p + c + dc] != 0.f;
        want = !any;
      }
    for (Isa isa : isas)
      ASSERT_EQ(image_ops::image_kernels(isa).has_zero_neighbourhood(plane.data(), size), want)
          << isa_name(isa) << " trial " << trial << " size " << size << " q " << q;
    (want ? yes : no)++;
  }
  EXPECT_GT(yes, 50);
  EXPECT_GT(no, 50);
}

TEST(ImageOpsKernels, ByteToFloatAndMedianMatchScalarOnEveryIsa) {
  std::mt19937 rng(test_seed() + 13);
  std::vector<Isa> isas{Isa::Scalar};
  for (Isa isa : {Isa::Avx2, Isa::Avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  for (int n : {1, 7, 15, 16, 17, 63, 64, 65, 100, 3600, 3601}) {
    std::vector<uint8_t> a(n), b(n), c(n);
    for (int i = 0; i < n; ++i) a[i] = rng(), b[i] = rng(), c[i] = rng();
    for (Isa isa : isas)
      for (int misalign : {0, 1}) {
        std::vector<float> buf(n + 32, -1.f);
        float* out = buf.data();
        while (reinterpret_cast<uintptr_t>(out) % 64) ++out;
        out += misalign;
        image_ops::image_kernels(isa).u8_to_float(a.data(), n, out);
        for (int i = 0; i < n; ++i) ASSERT_EQ(out[i], static_cast<float>(a[i])) << n << " " << i;
        ASSERT_EQ(out[n], -1.f) << "wrote past the end";
        std::vector<uint8_t> m(n);
        image_ops::image_kernels(isa).median3_u8(a.data(), b.data(), c.data(), n, m.data());
        for (int i = 0; i < n; ++i) {
          uint8_t v[3] = {a[i], b[i], c[i]};
          std::sort(v, v + 3);
          ASSERT_EQ(m[i], v[1]) << isa_name(isa) << " n " << n << " i " << i;
        }
      }
  }
}

}  // namespace
}  // namespace dome::test
