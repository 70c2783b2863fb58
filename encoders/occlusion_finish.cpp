// The end of an occlusion channel (15ch): each jitter realization's
// "max mean - mean" plane of the occluded voxels' cells (occlusion_kernels),
// dilated and min-max scaled like the other channels, then the per-pixel
// median of the realizations (occlusion.cpp describes the channel).
#include <algorithm>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail {

void finish_occlusion(const Job& job, const Setup& st, Workspace& ws, int p, float* plane,
                      float* out, bool zero) {
  const int S = st.size, P = S + 2, pixels = S * S;
  const int R = job.realizations;
  Projection& pr = ws.proj[p];
  if (ws.plane_scratch.size() < static_cast<size_t>(pixels)) ws.plane_scratch.resize(pixels);
  for (int r = 0; r < R; ++r) {
    float* img = R == 1 ? out : ws.images.data() + static_cast<size_t>(r) * pixels;
    const image_ops::Box b = pr.sbox[r];
    if (b.r0 <= b.r1) {
      // The plane kernel runs on whole vectors of 8 cells where the row
      // allows: the extra cells are empty, so they come out 0 as they are.
      const int w = std::min(S, (b.c1 - b.c0 + 8) & ~7);
      const int c0 = std::max(0, std::min(b.c0, S - w));
      const float top = occlusion_kernels().occlusion_plane(
          pr.sacc[r].data(), ws.count_shift, ws.inv_scale, S, b.r0, b.r1, c0, c0 + w - 1, plane,
          ws.plane_scratch.data());
      const float* in = plane;
      if (!zero) image_ops::dilate_scale(&in, 1, S, b, &img, top);
      // One span from the box's first to its last cell (the padding between
      // rows is 0 already).
      std::fill(plane + (b.r0 + 1) * P + c0 + 1, plane + (b.r1 + 1) * P + c0 + w + 1, 0.f);
    } else if (!zero) {
      std::fill(img, img + pixels, 0.f);
    }
    pr.sbox[r] = {1 << 30, -1, 1 << 30, -1};
  }
  if (zero || R == 1) return;
  const float* im = ws.images.data();
  if (R == 3) {
    occlusion_kernels().median3(im, im + pixels, im + 2 * pixels, pixels, out);
    return;
  }
  float v[kMaxRealizations];
  for (int i = 0; i < pixels; ++i) {
    for (int r = 0; r < R; ++r) v[r] = im[static_cast<size_t>(r) * pixels + i];
    std::nth_element(v, v + R / 2, v + R);
    out[i] = v[R / 2];
  }
}
}  // namespace dome::grasp_detail
