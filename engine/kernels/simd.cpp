#include "dome/engine/kernels/simd.hpp"

namespace dome::simd {

const KernelSet* kernel_set(Isa isa) {
  switch (isa) {
    case Isa::Scalar:
      return nullptr;
    case Isa::Avx2:
      return &avx2_kernels();
    case Isa::Avx512:
      return &avx512_kernels();
  }
  return nullptr;
}

int conv_tile_q(int out_channels) {
  // Fewest padded channels wins; among equals the larger tile (more reuse of
  // each input load). 20 -> 5, 50 -> 5, 16 -> 4, 12 -> 6.
  int best = 4;
  int best_padded = 1 << 30;
  for (int q : {4, 5, 6}) {
    const int padded = (out_channels + q - 1) / q * q;
    if (padded < best_padded || (padded == best_padded && q > best)) {
      best = q;
      best_padded = padded;
    }
  }
  return best;
}

}  // namespace dome::simd
