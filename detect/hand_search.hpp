// The per-orientation tests of GPD's hand search (detect/gpd_candidates.hpp)
// on a sample's neighbourhood in structure-of-arrays form (LocalPoints):
// the points are rotated into the hand frame once per orientation and every
// test is a branch-free SSE2 scan of the x / y arrays with early exits.
//
// Exactness: HandPoints and evaluate_fingers / deepest_bite /
// closing_region (detect/hand_points.hpp) compare float coordinates with
// double limits. Here each double limit t is replaced by the float that
// gives the same answer for every float v (v < t iff v < above(t), v > t iff
// v > below(t)), and the coordinates are computed with Eigen's float dot
// product order, so the results are identical bit for bit.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dome/detect/local_points.hpp"

namespace dome::detect {

// The smallest float >= t and the largest float <= t.
float float_above(double t);
float float_below(double t);

// An open interval (lo, hi) of float coordinates, from double limits.
struct FloatSpan {
  float lo, hi;
  static FloatSpan open(double lo, double hi) { return {float_below(lo), float_above(hi)}; }
};

// Hand-frame coordinates of `pts` for rotation R (columns approach,
// binormal, axis): x (NaN where |z| >= hand_height, i.e. outside the hand's
// height, and in the padding) and y, both pts.padded() long. Returns the
// minimum x over the points inside the height (+inf if none).
float to_hand_frame(const LocalPoints& pts, const Eigen::Matrix3f& R, float hand_height, float* x,
                    float* y);

// Copies to `out` (NaN-padded to a multiple of 4) the y of the points with
// x < x_limit; returns their count.
size_t lateral_below(const float* x, const float* y, size_t padded, float x_limit,
                     std::vector<float>& out);

// Whether any of the `n` (NaN-padded) values lies in span a or span b.
bool any_in_spans(const float* v, size_t n, FloatSpan a, FloatSpan b);

// The minimum x over points whose y lies in span a or span b (+inf if none).
float min_x_in_spans(const float* x, const float* y, size_t padded, FloatSpan a, FloatSpan b);

// Positions k with x[k] in xs and y[k] in ys, appended to `inside` (cleared
// first); lo / hi receive the extreme y of those points.
void points_in_box(const float* x, const float* y, size_t padded, FloatSpan xs, FloatSpan ys,
                   std::vector<int>& inside, float& lo, float& hi);

}  // namespace dome::detect
