// The end of a projection of the grasp-image encoder: the touched cells'
// normals (|R n| of each cell's winning point) and mean heights go into padded
// planes, which are dilated and min-max scaled into the output channels
// (image_ops), and the cells are reset for the next candidate.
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
  const int* touched = A.touched[p].data();
  const int ntouched = A.ntouched[p];
  const EncoderCloud& cloud = *job.cloud;
  auto channel = [&](int ch) { return out + static_cast<size_t>(ch) * pixels; };

  if (zero) {
    for (int t = 0; t < ntouched; ++t) acc[touched[t]] = CellAcc{0, 0, 0, 0.0};
  } else {
    const size_t cap = static_cast<size_t>(pixels) + 64;
    if (ws.fin_win.size() < cap) {
      ws.fin_win.resize(cap);
      ws.fin_pos.resize(cap);
      for (auto& v : ws.fin_val) v.resize(cap);
      ws.fin_bytes.resize(cap);
      ws.image8.resize(cap);
    }
    if (ws.plane8.empty()) ws.plane8.assign(image_ops::kU8PlaneBytes, 0);  // kept all zero
    uint32_t* win = ws.fin_win.data();
    int32_t* pos = ws.fin_pos.data();  // (row + 1) * 64 + col + 1
    float* hv = ws.fin_val[3].data();
    // Pass 1: the cells' records (reset while their lines are at hand),
    // their box and mean heights.
    image_ops::Box box{S, -1, S, -1};
    float hmax = 0;
    for (int t = 0; t < ntouched; ++t) {
      const int cell = touched[t];
      const CellAcc a = acc[cell];
      acc[cell] = CellAcc{0, 0, 0, 0.0};
      win[t] = a.win;
      const int r = ws.row_of[cell], c = ws.col_of[cell];
      box.r0 = std::min(box.r0, r);
      box.r1 = std::max(box.r1, r);
      box.c0 = std::min(box.c0, c);
      box.c1 = std::max(box.c1, c);
      pos[t] = (r + 1) * 64 + c + 1;
      if (L.height) {
        const float h = 1.f - static_cast<float>(a.hsum / a.count);
        hv[t] = h;
        hmax = std::max(hmax, h);
      }
    }
    // Pass 2 (vectors): the normal channels' values of the winners.
    const float nmax = finish_kernels().normal_values(win, ntouched, cloud.nx(), cloud.ny(),
                                                      cloud.nz(), st.R, ws.fin_val[0].data(),
                                                      ws.fin_val[1].data(), ws.fin_val[2].data());
    const int nch = L.height ? 4 : 3;
    float* dst[4];
    float top[4] = {nmax, nmax, nmax, hmax};  // the normals are scaled jointly
    for (int k = 0; k < 3; ++k) dst[k] = channel(L.normal_ch[p] + k);
    if (L.height) dst[3] = channel(L.height_ch[p]);
    if (image_ops::u8_applies(S, box)) {
      // Scaled cells, then dilated bytes: the same values (see image_ops).
      uint8_t* bytes = ws.fin_bytes.data();
      uint8_t* plane8 = ws.plane8.data();
      for (int k = 0; k < nch; ++k) {
        image_ops::scale_to_u8(ws.fin_val[k].data(), ntouched, top[k], bytes);
        for (int t = 0; t < ntouched; ++t) plane8[pos[t]] = bytes[t];
        image_ops::dilate_u8(plane8, S, box, ws.image8.data());
        image_ops::u8_to_float(ws.image8.data(), pixels, dst[k]);
      }
    } else {
      // Float planes (the grown box is the whole image).
      float* in[4] = {np[0], np[1], np[2], hp};
      for (int k = 0; k < nch; ++k)
        for (int t = 0; t < ntouched; ++t)
          in[k][(pos[t] >> 6) * P + (pos[t] & 63)] = ws.fin_val[k][t];
      const float* nin[3] = {np[0], np[1], np[2]};
      image_ops::dilate_scale(nin, 3, S, box, dst, nmax);
      if (L.height) {
        const float* hin = hp;
        image_ops::dilate_scale(&hin, 1, S, box, &dst[3], hmax);
      }
      for (int k = 0; k < nch; ++k)
        for (int t = 0; t < ntouched; ++t) in[k][(pos[t] >> 6) * P + (pos[t] & 63)] = 0.f;
    }
    if (L.shadow) finish_occlusion(job, st, ws, p, sp, channel(L.shadow_ch[p]), false);
  }
  A.ntouched[p] = 0;
  if (zero && L.shadow) finish_occlusion(job, st, ws, p, sp, nullptr, true);
}

}  // namespace dome::grasp_detail
