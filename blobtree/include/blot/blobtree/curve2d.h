// Variational implicit curves for the sketch module: a smooth 2D implicit function h fit to
// closed contours with a thin-plate radial basis function (ALGORITHMS.md §2.1 steps 2-4).
// Method of Turk & O'Brien, "Shape transformation using variational implicit functions"
// (SIGGRAPH 1999), as used for sketches by Karpenko, Hughes & Raskar, "Free-form sketching
// with variational implicit surfaces" (CGF 2002) and ShapeShop (Schmidt et al., SBIM 2005).
//
//   h(x) = sum_j w_j phi(|x - c_j|) + p0 + p1 x + p2 y,   phi(r) = r^2 log r,  phi(0) = 0,
//
// with h = 0 at each contour sample and h = +1 at each sample moved inward by k (about 0.75
// sample spacings, shrunk where the contour comes within k of itself). h > 0 inside, h < 0
// outside, h = 0 on the curve. Several contours are fit together: contours nested at an even
// depth are outer boundaries (counter-clockwise), odd depth are holes (clockwise), so the
// region between an outer and an inner contour is inside and a hole is outside.
//
// Coordinates: a 2D frame (x right, y up; sketch pixels, or world units in a sketch primitive's plane). Internally the samples
// are normalised to the unit box before the solve. Thread-safety: a fitted curve is immutable;
// evaluate it from any number of threads.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "blot/blobtree/vec2.h"

namespace blot::blobtree {

struct CurveFitOptions {
  // Inward offset of the h = +1 constraints, as a fraction of the contour's sample spacing.
  double offset_fraction = 0.75;
  // Centres closer than this (unit-box units after normalisation) are merged into one.
  double merge_tolerance = 1e-4;
  // Largest number of RBF centres (on-curve plus offset); contours are subsampled beyond.
  std::size_t max_centres = 2400;
};

class VariationalCurve {
 public:
  VariationalCurve() = default;

  // Fit to closed polygons in the sketch frame (first point not repeated), any orientation:
  // nesting decides which are holes. Duplicate and coincident points are merged.
  static VariationalCurve fitContours(std::span<const std::vector<Vec2>> contours,
                                      const CurveFitOptions& options = {});

  // h at p (sketch frame): > 0 inside, 0 on the curve, < 0 outside. Dimensionless.
  double value(const Vec2& p) const;
  // Gradient of h with respect to the sketch-frame position (1/pixel); points inward.
  Vec2 gradient(const Vec2& p) const;
  double valueAndGradient(const Vec2& p, Vec2& grad) const;
  // Batch evaluation: out[i] = h(p[i]); the spans must have the same size.
  void values(std::span<const Vec2> p, std::span<double> out) const;

  bool empty() const { return cx_.empty(); }
  // Bounding box of the on-curve samples (sketch frame).
  const Box2& bounds() const { return bounds_; }
  // The contours as fit: oriented with the interior on the left (outer CCW, holes CW).
  const std::vector<std::vector<Vec2>>& contours() const { return contours_; }
  // Nesting depth of each contour (0 = outer, 1 = hole, 2 = island in a hole, ...).
  const std::vector<int>& depths() const { return depths_; }
  std::size_t centreCount() const { return cx_.size(); }
  // Contour points and centres removed because they coincided with another one.
  std::size_t mergedCount() const { return merged_; }
  // Offset constraints dropped because no offset fit inside the local feature size.
  std::size_t droppedOffsets() const { return dropped_offsets_; }
  // Mean sample spacing of the contours (pixels).
  double spacing() const { return spacing_; }
  // Wall-clock time of the linear solve (milliseconds).
  double solveMilliseconds() const { return solve_ms_; }

 private:
  std::vector<std::vector<Vec2>> contours_;
  std::vector<int> depths_;
  Box2 bounds_;
  Vec2 origin_;                      // sketch-frame point mapped to 0 in the unit box
  double scale_ = 1;                 // unit-box units per pixel
  std::vector<double> cx_, cy_, w_;  // centres (unit box) and weights
  double p0_ = 0, p1_ = 0, p2_ = 0;  // affine part (unit box)
  std::size_t merged_ = 0, dropped_offsets_ = 0;
  double spacing_ = 0;
  double solve_ms_ = 0;
};

// Even-odd nesting depth of each closed contour: how many other contours contain it
// (tested with its first point).
std::vector<int> contourDepths(std::span<const std::vector<Vec2>> contours);

// Even-odd point-in-polygon test.
bool pointInPolygon(const Vec2& p, std::span<const Vec2> polygon);

}  // namespace blot::blobtree
