// The inner loops of the occlusion channels (occlusion.cpp), written once as
// plain loops the compiler vectorizes (occlusion_kernels.inc) and compiled for
// baseline x86-64, AVX2 and AVX-512 (occlusion_kernels*.cpp). All arithmetic is
// separate IEEE multiplies and adds (no fused multiply-add, see the .inc), so
// every ISA path produces the same bits; tests/encoders/occlusion_kernels_test
// compares them on random data. Internal to the encoders.
#pragma once

#include <cstdint>

#include "dome/engine/isa.hpp"

namespace dome::grasp_detail {

// One candidate's clip box: its hand frame h = R (p - s) (s, the sample, is
// the job's), the ray in that frame (ray_h) and the hand-frame box [elo, ehi].
struct RayClip {
  float R[3][3];
  float ray_h[3];
  float elo[3], ehi[3];
};

// Casting rays from points (world coordinates, float) along `ray` (world) in
// `steps` evenly spaced steps U = u[k], into a box of 3D voxels.
struct RayJob {
  const float* x;  // n points
  const float* y;
  const float* z;
  int n;
  // The clip boxes of the candidates of one hand set (one sample s). Per
  // ray, each box's steps are found by a float clip (every step at least
  // 10 um inside the box is among them, none more than 5 um outside: the
  // float rounding is below 1 um for points and samples within tens of
  // metres of the world origin); the steps marked run from the first step
  // of any box to the last step of any box (the hull: every step between
  // two of a ray's steps lies on the segment between them, so within 5 um
  // of the boxes' common world AABB).
  const RayClip* clips;
  int nclips;
  float s[3];
  // Exact marks: voxel (trunc((p + u[k] * ray) * inv_h)) - lat_lo, world
  // double.
  double ray[3];
  double inv_h;
  // ur[a][k] = u[k] * ray[a] (steps + 16 entries each, the last 16 repeat
  // step steps - 1): the same product as in the definition, made once.
  const double* ur[3];
  int steps;
  // The voxel box: it must hold the voxel of every position within 5 um of
  // the world AABB of the boxes (occlusion.cpp makes it so); there is no
  // per-mark test (a mark outside would land on another voxel, or on the
  // slack byte when its index is out of range).
  int lat_lo[3], dims[3];
  uint8_t slot;  // camera slot a: a voxel at a becomes a + 1
};

// Listed voxels (indices in the voxel box, dims[0] fastest) -> their world
// lattice keys and low corners relative to the sample, g h - s per world
// axis (double): once per hand set.
struct LatticeJob {
  const int32_t* idx;
  int n;
  int dims[3];
  int lat_lo[3];
  double s[3], h;
};

struct LatticeOut {  // n entries each
  double* dx;
  double* dy;
  double* dz;
  uint64_t* key;
};

// Low corners relative to the sample (LatticeOut) -> the hand frame R d,
// computed in double and rounded to float (the jitter works in float),
// keeping only those inside the hand-frame box [rlo, rhi] (the cuboid grown
// by the largest jitter shift: the others cannot enter it in any
// realization), with their quantiles g[r] of each realization r < ng.
struct VoxelJob {
  const double* dx;
  const double* dy;
  const double* dz;
  const uint64_t* key;  // if not null: the voxels' keys, kept along
  const float* const* g;
  int ng;
  int n;
  double R[3][3];
  double rlo[3], rhi[3];
};

struct VoxelOut {  // n entries each; the kept voxels, in input order
  float* hx;
  float* hy;
  float* hz;
  float* const* g;   // ng arrays
  uint64_t* key;     // the kept keys (if VoxelJob::key)
  int32_t* scratch;  // kCornerRun
};

constexpr int kCornerRun = 512;
constexpr int kMaxQuantileSets = 15;  // realizations (GraspImageEncoder: at most 15)

// One jitter realization, in float: each corner shifted by its quantile g
// along jh; its cells in the three
// projections, q_p = row * size + col, and the values e_z / size_z,
// e_x / size_x, e_y / size_y of the three projections (as
// trunc(value * scale), scale a power of two), added to the packed
// accumulators acc_p[q_p] += unit + trunc(value * scale). Corners outside the
// cuboid go to the dummy cells.
struct JitterJob {
  const float* hx;
  const float* hy;
  const float* hz;
  const float* g;  // the corners' normal quantiles in this realization
  int n;
  float jh[3];  // corner shift per unit of the normal quantile
  float x0, x1, y0, y1, z0, z1;
  float k0, k1, k2, iu0, iu1, iu2;
  float scale;    // fixed-point scale of a value (a power of two, at most 2^24)
  uint64_t unit;  // one count (a power of two above any per-cell value sum)
  int size;
};

constexpr int kJitterBlock = 256;

struct JitterOut {
  // size * size + 16 each; the 16 dummy cells collect the corners outside
  // the cuboid (their contents mean nothing and are never read).
  uint64_t* acc[3];
  // Scratch, kJitterBlock each: per projection the corners' cells (low 32
  // bits) and fixed-point values (high 32 bits).
  uint64_t* e0;
  uint64_t* e1;
  uint64_t* e2;
  // Inside corners: min, max of the cell along hand x, y, z; their count.
  int32_t* range;  // 7
};

struct OcclusionKernels {
  // Marks the voxels of job's rays in vox (dims[0] fastest; one slack byte
  // past the box, left 0) following the camera-slot rule; `scratch` holds at
  // least (2 + steps) * n + 16 int32.
  void (*mark_rays)(const RayJob& job, uint8_t* vox, int32_t* scratch);
  // Lists the voxels of the n-byte box vox that are at `want` (every
  // camera's mark), in increasing order, and resets the whole box to 0;
  // `list` has room for n + 64 entries. Returns their count.
  int (*list_voxels)(uint8_t* vox, int n, uint8_t want, int32_t* list);
  void (*lattice)(const LatticeJob& job, const LatticeOut& out);
  // Returns the number of voxels kept (see VoxelJob).
  int (*corners)(const VoxelJob& job, const VoxelOut& out);
  // out[i] = splitmix64 finalizer of key[i] + salt.
  void (*hashes)(const uint64_t* key, int n, uint64_t salt, uint64_t* out);
  // g[i] = table[(hash[i] >> shift) & 63] (a 64-entry table).
  void (*quantiles)(const uint64_t* hash, int n, int shift, const float* table, float* g);
  void (*jitter)(const JitterJob& job, const JitterOut& out);
  // One realization's "max mean - mean" plane of the cells in rows r0..r1,
  // columns c0..c1 (cells row-major, S per row; packed accumulators: count
  // = acc >> count_shift, value sum = (acc mod 2^count_shift) / scale) into
  // a zero padded plane (stride S + 2, pixel (y, x) at (y + 1) * (S + 2) +
  // x + 1); clears those accumulators; returns the largest value written.
  // `scratch` holds S * S floats.
  float (*occlusion_plane)(uint64_t* acc, int count_shift, double inv_scale, int S, int r0, int r1,
                           int c0, int c1, float* plane, float* scratch);
  // occlusion_plane's first half: the cells' means into scratch (rows of S
  // from (r0, c0): cell (y, x) at (y - r0) * S + x - c0; +inf for an empty
  // cell) and their largest in *top; clears the accumulators; returns the
  // largest value of the plane, top - (smallest mean).
  float (*occlusion_means)(uint64_t* acc, int count_shift, double inv_scale, int S, int r0, int r1,
                           int c0, int c1, float* scratch, float* top);
  // out[i] = median of a[i], b[i], c[i] (the three-realization channel).
  void (*median3)(const float* a, const float* b, const float* c, int n, float* out);
};

const OcclusionKernels& occlusion_kernels(Isa isa);
const OcclusionKernels& occlusion_kernels();  // for active_isa()

namespace occlusion_scalar {
const OcclusionKernels& kernels();
}
namespace occlusion_avx2 {
const OcclusionKernels& kernels();
}
namespace occlusion_avx512 {
const OcclusionKernels& kernels();
}

}  // namespace dome::grasp_detail
