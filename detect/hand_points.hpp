// The points around a sample expressed in a candidate hand's frame, and the
// geometric tests done on them: finger/palm collision, finger placements,
// pushing the hand forward, the closing region. Shared by GPD's candidate
// search and the quarter-dome pipeline.
//
// Hand-frame layout (GPD's, all relative to the sample, metres): the fingers
// extend along +x from the base (x = bottom) to the fingertips (x = top =
// "bite"); the closing region spans y in (center - a/2, center + a/2) with
// aperture a = hand_outer_diameter - 2 finger_width; each finger is
// finger_width wide beyond it; the hand spans z in (-hand_height, hand_height).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dome/detect/cloud.hpp"
#include "dome/encoders/geometry.hpp"

namespace dome::detect {

struct HandPoints {
  std::vector<float> x, y, z;  // hand-frame coordinates
  std::vector<int> index;      // index in the cloud
  size_t size() const { return x.size(); }
  // Rotates the neighbourhood `nbh` of `sample` into the frame R (columns
  // approach, binormal, axis), keeping points with |z| < hand_height.
  void build(const ProcessedCloud& cloud, const std::vector<int>& nbh,
             const Eigen::Vector3f& sample, const Eigen::Matrix3f& R, double hand_height);
};

// GPD's finger placements: the closing region's right edge s_i for
// i = 0..n-1 (s_i = i (outer_diameter - finger_width) / (n - 1)); the left
// edge is s_i - aperture.
std::vector<double> finger_placements(const HandGeometry& hand, int n);

// Which placements are free at a given bite: a point with x < bite inside a
// finger's lateral span blocks that placement; any point with x < bite -
// hand_depth (behind the base) blocks them all, and so does having no point
// with x < bite. only < 0: all placements, else only that one.
void evaluate_fingers(const HandPoints& pts, const HandGeometry& hand,
                      const std::vector<double>& placements, double bite, std::vector<char>& free,
                      int only = -1);

// GPD's "deepen hand" for the placement with closing-region right edge
// `right`: the bite raised from `bite` in steps of `step` (accumulated in
// double as GPD does, so the last step lands where GPD's does) while the
// fingers and the base stay free, up to hand_depth. Computed from the
// nearest blocking points instead of re-testing every step.
double deepest_bite(const HandPoints& pts, const HandGeometry& hand, double right, double bite,
                    double step);

// How far the hand can be pushed along +x before any part touches a point,
// computed directly: the fingertips may not pass the nearest point in a
// finger's span, the base may not pass the nearest point across the hand's
// width. Returns the bite (fingertip x), capped at hand_depth (sample at the
// base); a bite <= 0 means the fingers collide before reaching the sample.
double push_forward(const HandPoints& pts, const HandGeometry& hand, double center);

// Points strictly inside the closing region (bottom < x < top, |y - center|
// < aperture/2), as positions in `pts`. Returns their lateral extent (width)
// or -1 if empty.
double closing_region(const HandPoints& pts, const HandGeometry& hand, double bottom, double top,
                      double center, std::vector<int>& inside);

}  // namespace dome::detect
