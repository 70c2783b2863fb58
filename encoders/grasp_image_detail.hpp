// Internals shared by the grasp-image encoder's files (grasp_image.cpp,
// occlusion.cpp). Not part of the public API.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dome/encoders/cloud.hpp"
#include "dome/encoders/geometry.hpp"
#include "dome/encoders/grasp_image.hpp"
#include "dome/encoders/image_ops.hpp"
#include "dome/encoders/occlusion_kernels.hpp"

namespace dome::grasp_detail {

// Where each projection's images go in the output item (-1: not produced).
struct Layout {
  int channels, projections;
  bool height, shadow;
  int normal_ch[3], height_ch[3], shadow_ch[3];
};

Layout layout_of(GraspImageKind kind);

struct Job {
  const EncoderCloud* cloud;
  const Layout* layout;
  const ImageGeometry* image;
  const HandGeometry* hand;
  double radius;  // GPD's neighbourhood radius = shadow length
  double voxel;   // occlusion voxel size
  int steps;      // occlusion steps per ray
  int realizations;
};

// One candidate's constants.
struct Setup {
  double R[3][3];  // world -> hand: rows approach, binormal, axis
  double s[3];     // sample
  float sf[3];
  float radius2;
  double x0, x1, y0, y1, z0, z1;  // strict image cuboid, hand frame
  double k0, k1, k2;              // cells per metre along x, y, z
  double iu0, iu1, iu2;           // 1 / cuboid size along x, y, z
  double sx, sy, sz, cell;        // cuboid sizes, 1 / S
  double cb, ct, cc, chalf, chh;  // closing region
  int size;

  void to_hand(double px, double py, double pz, double& hx, double& hy, double& hz) const {
    const double dx = px - s[0], dy = py - s[1], dz = pz - s[2];
    hx = R[0][0] * dx + R[0][1] * dy + R[0][2] * dz;
    hy = R[1][0] * dx + R[1][1] * dy + R[1][2] * dz;
    hz = R[2][0] * dx + R[2][1] * dy + R[2][2] * dz;
  }
  bool in_cuboid(double hx, double hy, double hz) const {
    return hx > x0 && hx < x1 && hy > y0 && hy < y1 && hz > z0 && hz < z1;
  }
  bool in_closing(double hx, double hy, double hz) const {
    return hx > cb && hx < ct && std::fabs(hy - cc) < chalf && std::fabs(hz) < chh;
  }
  // World AABB of a hand-frame box.
  void world_box(const double lo[3], const double hi[3], Eigen::Vector3d& wlo,
                 Eigen::Vector3d& whi) const {
    for (int j = 0; j < 3; ++j) {
      double c = s[j], h = 0;
      for (int k = 0; k < 3; ++k) {
        c += R[k][j] * 0.5 * (lo[k] + hi[k]);
        h += std::fabs(R[k][j]) * 0.5 * (hi[k] - lo[k]);
      }
      wlo[j] = c - h;
      whi[j] = c + h;
    }
  }
};

Setup make_setup(const Job& job, const HandFrame& f);

// GPD's cell: floor(((h - lo) / size) / (1 / S)), clamped to S - 1. A
// multiplication gives the same integer except within rounding of a cell
// border, where the exact divisions decide (GPD's candidates put the sample
// itself exactly on a border: h = 0 and bottom a multiple of 5 mm).
inline int cell_of(double e, double size, double k, double cell, int S) {
  const double f = e * k;
  int c = static_cast<int>(f);
  const double r = f - c;
  if (r < 1e-7 || r > 1 - 1e-7) c = static_cast<int>(std::floor((e / size) / cell));
  return std::min(c, S - 1);
}

constexpr int kMaxRealizations = 15;

// The occlusion accumulators of one projection (the normal and height
// cells are grasp_image.cpp's per-cell records).
struct Projection {
  // Occlusion points, one set per jitter realization: dense per-cell packed
  // count and fixed-point value sum (occlusion.cpp), and the box of cells
  // touched (along hand x, y, z).
  std::vector<uint64_t> sacc[kMaxRealizations];
  image_ops::Box sbox[kMaxRealizations];

  void init(int cells, int realizations) {
    for (int r = 0; r < realizations; ++r) {  // + 16 dummy cells
      sacc[r].assign(cells + 16, 0);
      sbox[r] = {1 << 30, -1, 1 << 30, -1};
    }
  }
};

struct Workspace {
  Projection proj[3];
  std::vector<float> planes;  // 5 padded (S+2)^2 planes
  std::vector<float> images;  // one S^2 occlusion image (float fallback)
  // 15ch: the points within the neighbourhood radius of the last sample and
  // their centroid (if computed): the candidates of one hand set (the same
  // sample, one after another) share them.
  std::vector<uint32_t> neighbours;
  double centroid[3] = {0, 0, 0};
  bool centroid_ok = false;   // centroid computed for these neighbours
  bool has_centroid = false;  // ... and they have weight (else nothing is occluded)
  // Also shared (occlusion.cpp): the hand set's occluded voxels, listed
  // once (occ_ok): occ_listed of them, their low corners relative to the
  // sample (occ_d: x, y, z arrays) and their quantiles in each realization
  // (occ_g: one array per realization).
  bool occ_ok = false;
  bool occ_per_candidate = false;  // the set's candidates too far apart to share
  bool occ_shared = false;         // marked for several candidates: occ_d, occ_g made
  int occ_listed = 0;
  int occ_lat_lo[3] = {0, 0, 0}, occ_dims[3] = {0, 0, 0};  // the voxel box (vlist)
  double occ_s[3] = {0, 0, 0};                             // the sample
  std::vector<double> occ_d;
  std::vector<float> occ_g;
  std::vector<double> run_d;  // one run of corners (one candidate alone)
  std::vector<uint64_t> run_key;
  // Occlusion scratch: the candidates' clip boxes, the rays' points, the
  // voxel box, the occluded voxels and one realization's cells.
  std::vector<Setup> occ_setups;
  std::vector<RayClip> clips;
  std::vector<float> ray_x, ray_y, ray_z;
  std::vector<int32_t> ray_scratch, vlist, keep;
  std::vector<uint8_t> vox;
  std::vector<uint64_t> vkey, vhash;
  std::vector<uint64_t> e0, e1, e2;  // one realization's cells and values
  // One candidate's kept corners (hand frame) and their quantiles (cg: one
  // array of hx.size() per realization).
  std::vector<float> hx, hy, hz, cg;
  std::vector<float> plane_scratch;
  int count_shift = 48;  // of this candidate's packed occlusion accumulators
  double inv_scale = 1.0;
  std::vector<double> steps;  // U_k
  std::vector<double> ray_u;  // U_k * ray, per world axis
  // The end of a projection (grasp_image_finish.cpp): per touched cell its
  // winning point, count and height sum, its place in a padded plane of
  // 64-pixel rows (per cell: pos_of), its value in each channel (3 normals,
  // height) and the channels packed as bytes; the packed plane and image.
  std::vector<uint32_t> fin_win, fin_count, fin_packed, plane32, image32;
  std::vector<double> fin_hsum;
  std::vector<int32_t> fin_pos, pos_of;
  int pos_bits = 6;  // pos_of = (row + 1) << pos_bits | (col + 1)
  std::vector<float> fin_val[4];
  // The occlusion channels (occlusion_finish.cpp): an 8-bit plane, the
  // realizations' images and their median.
  std::vector<uint8_t> plane8, occlusion8;
};

// Per-cell accumulators of the projections (the occlusion channels keep
// theirs in Projection). One 24-byte record per cell, so a
// point's update touches one cache line per projection; kinds without
// heights keep only the key (8 bytes a cell: the table stays in the first
// level cache).
struct CellAcc {
  // 2^63 | (float bits of the squared distance) << 32 | input index: the
  // largest key is the farthest point, at equal distance the later input
  // point (PCL's order), in one unsigned comparison (squared distances are
  // >= +0, and such floats order like their bits). Input indices of distinct
  // points differ, so keys never tie, and the winner is the point of the
  // key's input index (EncoderCloud::point_of_input); bit 63 makes every
  // point's key nonzero, so key 0 marks an untouched cell.
  uint64_t key;
  uint32_t count;  // sum of weights; 0 = untouched
  double hsum;     // sum of weight * value
};
static_assert(sizeof(CellAcc) == 24, "one 24-byte record per cell");

struct Accum {
  std::vector<CellAcc> cells[3];  // kinds with heights
  std::vector<uint64_t> keys[3];  // kinds without heights: CellAcc::key only
  std::vector<int> touched[3];    // each cell at most once
  int ntouched[3] = {0, 0, 0};
};

// Fills the padded planes of projection p from its touched cells, dilates and
// scales them into the output item `out` (all zero if `zero`), and resets the
// cells it used (grasp_image_finish.cpp).
void finish_projection(const Job& job, const Setup& st, Workspace& ws, Accum& A, int p, float* out,
                       bool zero);

// The hand-frame box that every marked position whose voxel's low corner
// lies within reach[a] of the cuboid (per hand axis a) lies in, for voxels of
// size h (occlusion.cpp: the derivation).
void occlusion_mark_region(const Setup& st, double h, const double reach[3], double elo[3],
                           double ehi[3]);

// The candidates of one hand set (15ch: consecutive frames with one sample).
struct HandSetFrames {
  const HandFrame* frames;
  int count;
};

// Accumulates the jittered low corners (all realizations) of the occluded
// voxels that can reach the cuboid; the hand set's occluded voxels are
// marked by the first of its candidates to get here (ws.occ_ok false) for
// all of them. Returns the voxels in the cuboid.
size_t add_occlusion(const Job& job, const Setup& st, Workspace& ws, const double centroid[3],
                     const HandSetFrames& set);

// Projection p's occlusion channel into `out` (S*S floats, 0..255); resets
// the occlusion accumulators. `plane` is a zeroed padded plane (left zeroed).
void finish_occlusion(const Job& job, const Setup& st, Workspace& ws, int p, float* plane,
                      float* out, bool zero);

}  // namespace dome::grasp_detail
