// The end of a projection of the grasp-image encoder: the touched cells'
// normals (|R n| of each cell's winning point) and mean heights, scaled per
// cell and packed four channels to a 32-bit pixel, dilated as bytes and
// unpacked into the output channels (image_ops; the float planes and
// dilate_scale when the minimum is not known to be 0), and the cells reset
// for the next candidate. docs/encoders.md, "Image side, session 4".
#include <algorithm>
#include <cmath>

#include "dome/encoders/finish_kernels.hpp"
#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"

namespace dome::grasp_detail {

void finish_projection(const Job& job, const Setup& st, Workspace& ws, Accum& A, int p, float* out,
                       bool zero) {
  const Layout& L = *job.layout;
  const int S = st.size, P = S + 2, pixels = S * S;
  const size_t plane = static_cast<size_t>(P) * P;
  float* np[3] = {ws.planes.data(), ws.planes.data() + plane, ws.planes.data() + 2 * plane};
  float* hp = ws.planes.data() + 3 * plane;
  float* sp = ws.planes.data() + 4 * plane;
  CellAcc* acc = A.cells[p].data();
  uint64_t* keys = A.keys[p].data();
  const int* touched = A.touched[p].data();
  const int ntouched = A.ntouched[p];
  const EncoderCloud& cloud = *job.cloud;
  auto channel = [&](int ch) { return out + static_cast<size_t>(ch) * pixels; };

  if (zero) {
    for (int t = 0; t < ntouched; ++t) {
      if (L.height)
        acc[touched[t]] = CellAcc{};
      else
        keys[touched[t]] = 0;
    }
  } else {
    uint32_t* win = ws.fin_win.data();
    int32_t* pos = ws.fin_pos.data();  // (row + 1) << bits | (col + 1)
    const int bits = ws.pos_bits, low = (1 << bits) - 1;
    float* hv = ws.fin_val[3].data();
    // Pass 1: the cells' records (reset while their lines are at hand), the
    // winners (the points of the keys' input indices) and places.
    double* hsum = ws.fin_hsum.data();
    uint32_t* count = ws.fin_count.data();
    const uint32_t* point_of = cloud.point_of_input();
    if (L.height) {
      for (int t = 0; t < ntouched; ++t) {
        const int cell = touched[t];
        const CellAcc a = acc[cell];
        acc[cell] = CellAcc{};
        win[t] = point_of[static_cast<uint32_t>(a.key)];
        pos[t] = ws.pos_of[cell];
        hsum[t] = a.hsum;
        count[t] = a.count;
      }
    } else {
      for (int t = 0; t < ntouched; ++t) {
        const int cell = touched[t];
        win[t] = point_of[static_cast<uint32_t>(keys[cell])];
        keys[cell] = 0;
        pos[t] = ws.pos_of[cell];
      }
    }
    // Pass 2 (vectors): the box, the channels' values (the normals of the
    // winners, the mean heights).
    const FinishKernels& fk = finish_kernels();
    const float hmax = L.height ? fk.height_values(hsum, count, ntouched, hv) : 0.f;
    int b[4];
    fk.box_of(pos, ntouched, bits, b);
    const image_ops::Box box{b[0], b[1], b[2], b[3]};
    const float nmax =
        fk.normal_values(win, ntouched, cloud.nx(), cloud.ny(), cloud.nz(), st.R,
                         ws.fin_val[0].data(), ws.fin_val[1].data(), ws.fin_val[2].data());
    const int nch = L.height ? 4 : 3;
    float* dst[4];
    const float top[4] = {nmax, nmax, nmax, hmax};  // the normals are scaled jointly
    for (int k = 0; k < 3; ++k) dst[k] = channel(L.normal_ch[p] + k);
    if (L.height) dst[3] = channel(L.height_ch[p]);
    const float* val[4] = {ws.fin_val[0].data(), ws.fin_val[1].data(), ws.fin_val[2].data(), hv};
    if (image_ops::u8_applies(S, box) ||
        (S <= image_ops::kMaxU8Size && image_ops::has_untouched_neighbourhood(pos, ntouched, S))) {
      // The minimum is 0. The channels' scaled cells packed in 32-bit
      // pixels, dilated as bytes: the same values (see image_ops).
      uint32_t* packed = ws.fin_packed.data();
      uint32_t* plane32 = ws.plane32.data();
      image_ops::scale_pack(val, top, nch, ntouched, packed);
      for (int t = 0; t < ntouched; ++t) plane32[pos[t]] = packed[t];
      image_ops::dilate_packed(plane32, S, box, ws.image32.data());
      image_ops::unpack_to_float(ws.image32.data(), pixels, nch, dst);
    } else {
      // Float planes (every pixel's neighbourhood has a cell: the minimum is
      // not known before the dilation).
      float* in[4] = {np[0], np[1], np[2], hp};
      for (int k = 0; k < nch; ++k)
        for (int t = 0; t < ntouched; ++t) in[k][(pos[t] >> bits) * P + (pos[t] & low)] = val[k][t];
      const float* nin[3] = {np[0], np[1], np[2]};
      image_ops::dilate_scale(nin, 3, S, box, dst, nmax);
      if (L.height) {
        const float* hin = hp;
        image_ops::dilate_scale(&hin, 1, S, box, &dst[3], hmax);
      }
      for (int k = 0; k < nch; ++k)
        for (int t = 0; t < ntouched; ++t) in[k][(pos[t] >> bits) * P + (pos[t] & low)] = 0.f;
    }
    if (L.shadow) finish_occlusion(job, st, ws, p, sp, channel(L.shadow_ch[p]), false);
  }
  A.ntouched[p] = 0;
  if (zero && L.shadow) finish_occlusion(job, st, ws, p, sp, nullptr, true);
}

}  // namespace dome::grasp_detail
