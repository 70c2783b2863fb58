// The end of a projection of the grasp-image encoder: the touched cells'
// normals (|R n| of each cell's winning point) and mean heights go into padded
// planes, which are dilated and min-max scaled into the output channels
// (image_ops), and the cells are reset for the next candidate.
#include <algorithm>
#include <cmath>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/image_ops.hpp"

namespace dome::grasp_detail {

// Fills the padded planes from the touched cells, dilates into the output,
// scales, and resets the cells it used.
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
  const int* pad_of = ws.pad_of.data();
  auto channel = [&](int ch) { return out + static_cast<size_t>(ch) * pixels; };

  if (!zero) {
    image_ops::Box box{S, -1, S, -1};
    float nmax = 0, hmax = 0;
    for (int t = 0; t < ntouched; ++t) {
      const int cell = touched[t];
      const CellAcc a = acc[cell];
      acc[cell] = CellAcc{0, 0, 0, 0.0};  // reset while its line is at hand
      const uint32_t i = a.win;
      const double n[3] = {cloud.nx()[i], cloud.ny()[i], cloud.nz()[i]};
      const int r = ws.row_of[cell], c = ws.col_of[cell];
      box.r0 = std::min(box.r0, r);
      box.r1 = std::max(box.r1, r);
      box.c0 = std::min(box.c0, c);
      box.c1 = std::max(box.c1, c);
      const int q = (r + 1) * P + c + 1;
      for (int k = 0; k < 3; ++k) {
        const float m = static_cast<float>(
            std::fabs(st.R[k][0] * n[0] + st.R[k][1] * n[1] + st.R[k][2] * n[2]));
        np[k][q] = m;
        nmax = std::max(nmax, m);
      }
      if (L.height) {
        const float h = 1.f - static_cast<float>(a.hsum / a.count);
        hp[q] = h;
        hmax = std::max(hmax, h);
      }
    }
    float* nch[3];
    for (int k = 0; k < 3; ++k) nch[k] = channel(L.normal_ch[p] + k);
    const float* nin[3] = {np[0], np[1], np[2]};
    image_ops::dilate_scale(nin, 3, S, box, nch, nmax);
    if (L.height) {
      float* hch = channel(L.height_ch[p]);
      const float* hin = hp;
      image_ops::dilate_scale(&hin, 1, S, box, &hch, hmax);
    }
    if (L.shadow) finish_occlusion(job, st, ws, p, sp, channel(L.shadow_ch[p]), false);
  }
  for (int t = 0; t < ntouched; ++t) {
    const int cell = touched[t];
    const int q = pad_of[cell];
    np[0][q] = np[1][q] = np[2][q] = hp[q] = 0.f;
    if (zero) acc[cell] = CellAcc{0, 0, 0, 0.0};
  }
  A.ntouched[p] = 0;
  if (zero && L.shadow) finish_occlusion(job, st, ws, p, sp, nullptr, true);
}

}  // namespace dome::grasp_detail
