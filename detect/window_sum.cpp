#include "dome/detect/window_sum.hpp"

#include "dome/engine/isa.hpp"

namespace dome::detect {

void window_sum_pool2_plain(const float* w0, const float* w1, const float* w2, long ld, int C,
                            float bias, bool relu, float* dst) {
  const int PC = C / 2;
  float m[1024];  // vertical maxima of one row pair; C <= 1024 (crop_size limit)
  for (int py = 0; py < PC; ++py) {
    const long r0 = 2L * py * ld, r1 = r0 + ld;
    for (int x = 0; x < 2 * PC; ++x) {
      const float a = (w0[r0 + x] + w1[r0 + x]) + w2[r0 + x];
      const float b = (w0[r1 + x] + w1[r1 + x]) + w2[r1 + x];
      m[x] = a > b ? a : b;
    }
    float* out = dst + static_cast<long>(py) * PC;
    for (int px = 0; px < PC; ++px) {
      const float v = (m[2 * px] > m[2 * px + 1] ? m[2 * px] : m[2 * px + 1]) + bias;
      out[px] = relu && !(v > 0) ? 0.f : v;
    }
  }
}

void window_sum_pool2(const float* w0, const float* w1, const float* w2, long ld, int C, float bias,
                      bool relu, float* dst) {
  static const bool simd = active_isa() == Isa::Avx512;
  if (simd) return window_sum_pool2_avx512(w0, w1, w2, ld, C, bias, relu, dst);
  window_sum_pool2_plain(w0, w1, w2, ld, C, bias, relu, dst);
}

}  // namespace dome::detect
