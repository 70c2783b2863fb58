// Baseline parts of the BF16 path (bf16.hpp): the CPU check, the rounding
// definition and weight packing.
#include "dome/engine/kernels/bf16.hpp"

#include <cstring>

namespace dome::simd {

bool bf16_supported() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

uint16_t bf16_bits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  if ((u & 0x7f800000u) == 0x7f800000u && (u & 0x7fffffu))
    return static_cast<uint16_t>((u >> 16) | 0x40u);  // quiet NaN, never rounded to infinity
  return static_cast<uint16_t>((u + 0x7fffu + ((u >> 16) & 1u)) >> 16);
}

float bf16_round(float x) {
  const uint32_t u = static_cast<uint32_t>(bf16_bits(x)) << 16;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

void pack_conv_bf16(const float* w, int O, int C, int K, int Q, uint32_t* out) {
  const int groups = (O + Q - 1) / Q, pairs = (C + 1) / 2, kk = K * K;
  std::memset(out, 0, sizeof(uint32_t) * static_cast<size_t>(groups) * pairs * kk * Q);
  for (int o = 0; o < O; ++o)
    for (int c = 0; c < C; ++c)
      for (int t = 0; t < kk; ++t) {
        const uint32_t bits = bf16_bits(w[(static_cast<long>(o) * C + c) * kk + t]);
        uint32_t& dst = out[((static_cast<long>(o / Q) * pairs + c / 2) * kk + t) * Q + o % Q];
        dst |= c % 2 ? bits << 16 : bits;
      }
}

}  // namespace dome::simd
