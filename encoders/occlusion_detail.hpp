// Internals of the occlusion channels (15ch) shared by occlusion.cpp (the
// definition and the per-candidate work) and occlusion_hand_set.cpp (the
// hand set's marks). Not part of the public API.
#pragma once

#include <cstdint>
#include <vector>

#include "dome/encoders/grasp_image_detail.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail {

// One candidate's occlusion geometry: the jitter direction (1,1,1) * 0.3 *
// voxel in the hand frame (jh) and, per hand axis, the largest corner shift
// (reach); corners farther than that from the cuboid cannot matter, and
// occlusion_mark_region gives the box [elo, ehi] the marked positions of
// those that can lie in. (The jitter itself is float: reach covers its
// rounding, about 1e-9 m.) The voxel box: every step mark_rays makes lies
// within 5 um of [elo, ehi] per hand axis (RayJob), hence within 5 sqrt 3 <
// 10 um of [wlo, whi] (that box's world AABB) per world axis; a mark's voxel
// trunc(q * inv_h), computed as in mark_rays, is monotonic in q, so the voxels
// lat_lo = trunc((wlo - 10 um) inv_h) .. lat_hi = trunc((whi + 10 um) inv_h)
// hold every mark.
struct CandidateRegion {
  float jh[3];
  double reach[3];
  double elo[3], ehi[3];
  int lat_lo[3], lat_hi[3];
};

CandidateRegion candidate_region(const Setup& st, double h);

// The lattice kernel's job for n of the hand set's listed voxels (ws.occ_*).
LatticeJob lattice_job(const Workspace& ws, const int32_t* idx, int n, double h);

// g[r][i] = the normal quantile of voxel keys[i] in realization r, for every
// realization of the job (`hash`: n entries of scratch).
void occlusion_quantiles(const Job& job, const uint64_t* keys, int n, uint64_t* hash,
                         float* const* g);

// The occluded voxels of the hand set whose candidates' setups are `set`
// (one sample), for the neighbourhood in ws: ws.occ_listed voxels in ws.vlist
// (the box ws.occ_lat_lo, ws.occ_dims), and for several candidates their
// corners and quantiles (ws.occ_d, ws.occ_g; ws.occ_shared).
void mark_hand_set(const Job& job, const std::vector<Setup>& set, Workspace& ws,
                   const double centroid[3]);

}  // namespace dome::grasp_detail
