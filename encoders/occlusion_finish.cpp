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
  // The realizations' images as bytes (their values are the integers
  // 0..255), each with the 64 bytes of slack of the 8-bit kernels.
  const size_t stride = static_cast<size_t>(pixels) + 64;
  for (int r = 0; r < R; ++r) {
    uint8_t* img8 = zero ? nullptr : ws.occlusion8.data() + r * stride;
    const image_ops::Box b = pr.sbox[r];
    if (b.r0 <= b.r1) {
      // The plane kernel runs on whole vectors of 8 cells where the row
      // allows: the extra cells are empty, so they come out 0 as they are.
      const int w = std::min(S, (b.c1 - b.c0 + 8) & ~7);
      const int c0 = std::max(0, std::min(b.c0, S - w));
      if (!zero && image_ops::u8_applies(S, b)) {
        // The minimum is 0 (the grown box leaves a pixel out): the cells'
        // means scaled straight to bytes, then dilated as bytes (the same
        // values as scaling the dilated float plane, see image_ops).
        float mean_top;
        const float largest = occlusion_kernels().occlusion_means(
            pr.sacc[r].data(), ws.count_shift, ws.inv_scale, S, b.r0, b.r1, c0, c0 + w - 1,
            ws.plane_scratch.data(), &mean_top);
        image_ops::means_scale_u8(ws.plane_scratch.data(), S, {b.r0, b.r1, c0, c0 + w - 1},
                                  mean_top, largest, ws.plane8.data(), img8);
        pr.sbox[r] = {1 << 30, -1, 1 << 30, -1};
        continue;
      }
      const float top = occlusion_kernels().occlusion_plane(
          pr.sacc[r].data(), ws.count_shift, ws.inv_scale, S, b.r0, b.r1, c0, c0 + w - 1, plane,
          ws.plane_scratch.data());
      // The grown box is the whole image: the cells can still be scaled
      // first if some pixel's whole neighbourhood is 0 (the minimum).
      if (!zero && S <= image_ops::kMaxU8Size && image_ops::has_zero_neighbourhood(plane, S)) {
        // Scaled, then dilated as bytes (the same values, see image_ops);
        // the kernel clears the plane (its non-zero cells lie in b).
        image_ops::dilate_scale_u8(plane, S, b, top, ws.plane8.data(), img8);
        pr.sbox[r] = {1 << 30, -1, 1 << 30, -1};
        continue;
      }
      if (!zero) {
        // The grown box is the whole image: the float kernel.
        float* img = ws.images.data();
        const float* in = plane;
        image_ops::dilate_scale(&in, 1, S, b, &img, top);
        for (int i = 0; i < pixels; ++i) img8[i] = static_cast<uint8_t>(img[i]);
      }
      // One span from the box's first to its last cell (the padding between
      // rows is 0 already).
      std::fill(plane + (b.r0 + 1) * P + c0 + 1, plane + (b.r1 + 1) * P + c0 + w + 1, 0.f);
    } else if (!zero) {
      std::fill(img8, img8 + pixels, uint8_t{0});
    }
    pr.sbox[r] = {1 << 30, -1, 1 << 30, -1};
  }
  if (zero) return;
  const uint8_t* im = ws.occlusion8.data();
  if (R == 1) {
    image_ops::u8_to_float(im, pixels, out);
    return;
  }
  if (R == 3) {
    uint8_t* median = ws.occlusion8.data() + R * stride;
    image_ops::median3_u8(im, im + stride, im + 2 * stride, pixels, median);
    image_ops::u8_to_float(median, pixels, out);
    return;
  }
  uint8_t v[kMaxRealizations];
  for (int i = 0; i < pixels; ++i) {
    for (int r = 0; r < R; ++r) v[r] = im[r * stride + i];
    std::nth_element(v, v + R / 2, v + R);
    out[i] = v[R / 2];
  }
}
}  // namespace dome::grasp_detail
