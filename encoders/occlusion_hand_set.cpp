// The occlusion channels' marks (15ch): the occluded voxels of a hand set,
// marked once for all its candidates (occlusion.cpp uses them per candidate).
#include <algorithm>
#include <climits>
#include <cmath>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/occlusion_detail.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail {

// The occluded voxels of a hand set (ws.occ_*): marked once for all its
// candidates, each ray over the hull of its steps in the candidates' boxes,
// into one byte box around all of them. A candidate then keeps the voxels
// whose corners can reach its cuboid (corners()): exactly those its own box
// alone gives, since every step in such a voxel lies at least 10 um inside
// that candidate's box, so its own clip marks it too (occlusion_mark_region,
// RayJob). The voxels are listed in lattice order (z, y, x), which does not
// depend on the box either.
void mark_hand_set(const Job& job, const std::vector<Setup>& set, Workspace& ws,
                   const double centroid[3]) {
  const EncoderCloud& cloud = *job.cloud;
  const double h = job.voxel, inv_h = 1.0 / h;
  ws.occ_listed = 0;
  // Cameras that see at least one neighbourhood point take part; the
  // occluded set is what all of them miss (GPD intersects the cameras'
  // sets): camera slot a raises a voxel from a to a + 1, so the occluded
  // voxels end at `active`.
  uint32_t seen = 0;
  for (uint32_t i : ws.neighbours) seen |= cloud.mask()[i];
  const int ncam = static_cast<int>(cloud.cameras().size());
  int active = 0;
  for (int c = 0; c < ncam; ++c) active += (seen >> c) & 1u;
  if (active == 0) return;

  // The candidates' clip boxes and the voxel box around all of them.
  ws.clips.resize(set.size());
  int lat_lo[3] = {INT_MAX, INT_MAX, INT_MAX}, lat_hi[3] = {INT_MIN, INT_MIN, INT_MIN};
  float sf[3] = {0, 0, 0};
  for (size_t n = 0; n < set.size(); ++n) {
    const Setup& st = set[n];
    const CandidateRegion c = candidate_region(st, h);
    RayClip& cl = ws.clips[n];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) cl.R[a][b] = static_cast<float>(st.R[a][b]);
      cl.elo[a] = static_cast<float>(c.elo[a]);
      cl.ehi[a] = static_cast<float>(c.ehi[a]);
      lat_lo[a] = std::min(lat_lo[a], c.lat_lo[a]);
      lat_hi[a] = std::max(lat_hi[a], c.lat_hi[a]);
      sf[a] = st.sf[a];  // the same sample for the whole set
    }
  }
  int dims[3];
  for (int k = 0; k < 3; ++k) dims[k] = lat_hi[k] - lat_lo[k] + 1;
  const size_t nvox = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
  // One byte per voxel of the box, all zero between hand sets (list_voxels
  // resets it below).
  if (ws.vox.size() < nvox + 8) ws.vox.resize(nvox + 8, 0);

  const int K = job.steps;
  if (static_cast<int>(ws.steps.size()) != K + 16) {
    ws.steps.resize(K + 16);  // + 16 padding entries for whole vectors
    for (int k = 0; k < K + 16; ++k) ws.steps[k] = (std::min(k, K - 1) + 0.5) / K;
  }
  const OcclusionKernels& kern = occlusion_kernels();
  RayJob rj{};
  rj.clips = ws.clips.data();
  rj.nclips = static_cast<int>(set.size());
  for (int a = 0; a < 3; ++a) {
    rj.s[a] = sf[a];
    rj.lat_lo[a] = lat_lo[a];
    rj.dims[a] = dims[a];
  }
  rj.inv_h = inv_h;
  rj.steps = K;
  ws.ray_u.resize(3 * static_cast<size_t>(K + 16));
  for (int a = 0; a < 3; ++a) rj.ur[a] = ws.ray_u.data() + a * (K + 16);
  const size_t nb = ws.neighbours.size();
  if (ws.ray_x.size() < nb) {
    for (auto* v : {&ws.ray_x, &ws.ray_y, &ws.ray_z}) v->resize(nb);
  }
  int slot = 0;
  for (int c = 0; c < ncam; ++c) {
    if (!((seen >> c) & 1u)) continue;
    const int this_slot = slot++;
    const Eigen::Vector3d& cam = cloud.cameras()[c];
    const double d[3] = {centroid[0] - cam[0], centroid[1] - cam[1], centroid[2] - cam[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0)) continue;  // camera at the centroid: no direction, nothing occluded
    for (int k = 0; k < 3; ++k) rj.ray[k] = job.radius * d[k] / len;
    for (RayClip& cl : ws.clips)
      for (int k = 0; k < 3; ++k)
        cl.ray_h[k] = static_cast<float>(cl.R[k][0] * rj.ray[0] + cl.R[k][1] * rj.ray[1] +
                                         cl.R[k][2] * rj.ray[2]);
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < K + 16; ++k) ws.ray_u[a * (K + 16) + k] = ws.steps[k] * rj.ray[a];
    // The points this camera sees (branch-free compaction).
    const uint32_t bit = 1u << c;
    const float *X = cloud.x(), *Y = cloud.y(), *Z = cloud.z();
    const uint32_t* mask = cloud.mask();
    float *rx = ws.ray_x.data(), *ry = ws.ray_y.data(), *rz = ws.ray_z.data();
    size_t rays = 0;
    for (uint32_t i : ws.neighbours) {
      rx[rays] = X[i];
      ry[rays] = Y[i];
      rz[rays] = Z[i];
      rays += (mask[i] & bit) != 0;
    }
    rj.x = rx;
    rj.y = ry;
    rj.z = rz;
    rj.n = static_cast<int>(rays);
    rj.slot = static_cast<uint8_t>(this_slot);
    const size_t need = (2 + static_cast<size_t>(K)) * rays + 16;
    if (ws.ray_scratch.size() < need) ws.ray_scratch.resize(need);
    kern.mark_rays(rj, ws.vox.data(), ws.ray_scratch.data());
  }
  // The occluded voxels (every active camera marked them); the box is reset.
  if (ws.vlist.size() < nvox + 64) ws.vlist.resize(nvox + 64);
  const int listed = kern.list_voxels(ws.vox.data(), static_cast<int>(nvox),
                                      static_cast<uint8_t>(active), ws.vlist.data());
  ws.occ_listed = listed;
  for (int k = 0; k < 3; ++k) {
    ws.occ_lat_lo[k] = lat_lo[k];
    ws.occ_dims[k] = dims[k];
    ws.occ_s[k] = set[0].s[k];
  }
  ws.occ_shared = set.size() > 1;
  if (listed == 0 || !ws.occ_shared) return;
  // For several candidates, their low corners relative to the sample and
  // their quantiles in every realization (a table lookup of the voxel
  // hash's bits), once. (One candidate alone first drops the voxels that
  // cannot reach its cuboid: add_occlusion.)
  const size_t n = static_cast<size_t>(listed);
  ws.occ_d.resize(3 * n);
  for (auto* v : {&ws.vkey, &ws.vhash}) v->resize(n);
  const int R = job.realizations;
  ws.occ_g.resize(static_cast<size_t>(R) * n);
  const LatticeJob lj = lattice_job(ws, ws.vlist.data(), listed, h);
  kern.lattice(lj, {ws.occ_d.data(), ws.occ_d.data() + n, ws.occ_d.data() + 2 * n, ws.vkey.data()});
  float* g[kMaxQuantileSets];
  for (int r = 0; r < R; ++r) g[r] = ws.occ_g.data() + r * n;
  occlusion_quantiles(job, ws.vkey.data(), listed, ws.vhash.data(), g);
}

}  // namespace dome::grasp_detail
