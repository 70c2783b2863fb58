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

// Casting rays from points (world coordinates, float) along `ray` (world) in
// `steps` evenly spaced steps U = u[k], into a box of 3D voxels.
struct RayJob {
  const float* x;  // n points
  const float* y;
  const float* z;
  int n;
  // Hand frame of the candidate: h = R (p - s); the ray in the hand frame is
  // ray_h; only steps whose position may lie in [elo, ehi] (hand frame) are
  // marked (a conservative float clip widened by two steps).
  float R[3][3];
  float s[3];
  float ray_h[3];
  float elo[3], ehi[3];
  // Exact marks: voxel (trunc((p + u[k] * ray) / h)) - lat_lo, world double.
  double ray[3];
  double inv_h;
  const double* u;  // steps + 16 entries (the last 16 repeat u[steps - 1])
  int steps;
  int lat_lo[3], dims[3];  // voxel box; marks outside it are dropped
  uint8_t slot;            // camera slot a: a voxel at a becomes a + 1
};

// Listed voxels (indices in the voxel box, dims[0] fastest) -> their world
// lattice keys and low corners in the hand frame, keeping only the occluded
// ones (vox[idx] == want: every active camera marked them) whose corners lie
// inside the hand-frame box [rlo, rhi] (the cuboid grown by the largest
// jitter shift: the others cannot enter it in any realization). Resets
// vox[idx] to 0 for every listed voxel.
struct VoxelJob {
  const int32_t* idx;
  int n;
  uint8_t* vox;
  uint8_t want;
  int dims[3];
  int lat_lo[3];
  double R[3][3], s[3], h;
  double rlo[3], rhi[3];
};

struct VoxelOut {  // n entries each; the kept voxels first, in input order
  double* hx;
  double* hy;
  double* hz;
  uint64_t* key;
  int32_t* scratch;  // 4 n
};

// One jitter realization: each corner shifted by its quantile
// g = table[(hash >> shift) & 1023] along jh; its cells in the three
// projections, q_p = row * size + col, and the values e_z / size_z,
// e_x / size_x, e_y / size_y of the three projections, added to the packed
// accumulators acc_p[q_p] += unit + round(value * scale). Corners outside the
// cuboid add nothing.
struct JitterJob {
  const double* hx;
  const double* hy;
  const double* hz;
  const uint64_t* hash;
  int n;
  int shift;            // bits of hash to drop (10 bits per realization)
  double jh[3];         // corner shift per unit of the normal quantile
  const double* table;  // 1024 normal quantiles
  double x0, x1, y0, y1, z0, z1;
  double k0, k1, k2, iu0, iu1, iu2;
  double scale;   // fixed-point scale of a value (a power of two)
  uint64_t unit;  // one count (a power of two above any per-cell value sum)
  int size;
};

constexpr int kJitterBlock = 256;

struct JitterOut {
  uint64_t* acc[3];  // size * size + 16 each (16 dummy cells, left 0)
  // Scratch, kJitterBlock each.
  int32_t* q0;
  int32_t* q1;
  int32_t* q2;
  uint64_t* a0;
  uint64_t* a1;
  uint64_t* a2;
  int32_t* c0;
  int32_t* c1;
  int32_t* c2;
  double* g;
  // Inside corners: min, max of the cell along hand x, y, z; their count.
  int32_t* range;  // 7
};

struct OcclusionKernels {
  // Marks the voxels of job's rays in vox (dims[0] fastest; one slack byte
  // past the box, left 0) following the camera-slot rule; `scratch` holds at
  // least (2 + steps) * n + 16 int32. Slot 0 appends every voxel it raises
  // from 0 to 1 to `list` (first-mark order; room for n * steps entries) and
  // returns their count; other slots return 0.
  int (*mark_rays)(const RayJob& job, uint8_t* vox, int32_t* scratch, int32_t* list);
  // Returns the number of voxels kept (see VoxelJob).
  int (*corners)(const VoxelJob& job, const VoxelOut& out);
  // out[i] = splitmix64 finalizer of key[i] + salt.
  void (*hashes)(const uint64_t* key, int n, uint64_t salt, uint64_t* out);
  void (*jitter)(const JitterJob& job, const JitterOut& out);
  // One realization's "max mean - mean" plane of the cells in rows r0..r1,
  // columns c0..c1 (cells row-major, S per row; packed accumulators: count
  // = acc >> count_shift, value sum = (acc mod 2^count_shift) / scale) into
  // a zero padded plane (stride S + 2, pixel (y, x) at (y + 1) * (S + 2) +
  // x + 1); clears those accumulators; returns the largest value written.
  // `scratch` holds S * S floats.
  float (*occlusion_plane)(uint64_t* acc, int count_shift, double inv_scale, int S, int r0, int r1,
                           int c0, int c1, float* plane, float* scratch);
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
