// Bounded 2D template fields for the sketch module (ALGORITHMS.md §2.2): a variational curve
// (Turk & O'Brien 1999; Karpenko, Hughes & Raskar 2002) turned into the bounded, C1 field
// that ShapeShop (Schmidt et al., SBIM 2005; "Implicit sweep surfaces", 2005) sweeps and
// inflates. The variational function is not a distance, so it is sampled and rebuilt:
//
//   1. sample h on a grid over the curve's bounds plus the support margin (128^2 default),
//      coarse to fine: h on every 8th node, then only at the corners of the cells that the
//      zero set cuts, found by tracing it from the cells along the curve's samples (and from
//      crossings of the coarse lattice); elsewhere only the sign of h is needed, and it is
//      that of the neighbouring nodes;
//   2. extract the zero contour with marching squares as polylines;
//   3. at each node take the exact point-to-segment distance to those polylines, signed by h
//      (negative inside), testing only the segments (from a bucket grid) that can be nearest;
//   4. blur by 1-2 cells to round off the medial-axis ridge (no spine crease after inflation);
//   5. reconstruct with C1 Catmull-Rom bicubic interpolation;
//   6. map to f_C = g(max(0, s + t0 R) / R), g(t) = (1 - t^2)^3 (Wyvill), t0 = sqrt(1 - 2^-1/3):
//      0.5 on the contour, 1 deeper than t0 R inside, 0 beyond (1 - t0) R outside.
//
// f_C is 0 outside the grid; the grid covers the whole support. Coordinates are the sketch
// frame of stroke.h (x right, y up, pixels). Thread-safety: an immutable value after build();
// evaluate it from any number of threads.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/vec2.h"

namespace blot::blobtree {

struct TemplateOptions {
  // Grid nodes along the longer side of the grid box (cells are square); at least 16.
  int resolution = 128;
  // Radius of influence R in sketch-frame pixels; 0 picks 0.15 x the larger side of the
  // curve's bounds.
  double radius = 0;
  // Gaussian blur of the signed-distance grid, standard deviation in cells (0 = none).
  double blur_cells = 1.5;
  // Template of the region united with its mirror image in the line x = 0 (h sampled as
  // max(h(x, y), h(-x, y))), for a surface of revolution whose contour crosses its axis
  // (ALGORITHMS.md §2.5, spherical case). The grid is then symmetric about x = 0 (an odd
  // node count with a node column on x = 0), so the field is even in x and its x derivative
  // vanishes on the axis; the bounds (and the default radius) are those of the union.
  bool mirror_x = false;
  // Evaluate h at every node and measure every node's distance against every contour
  // segment: the slow reference that the default (coarse-to-fine h, bucketed distances) is
  // tested against. Both give the same contour and distances, except that the default can
  // miss a piece of the zero set smaller than 8 cells that lies away from the curve's
  // samples and holds no node it evaluates (only spurious loops of a poor fit are so small).
  bool exhaustive = false;
};

// A polyline of the extracted zero contour (sketch frame); closed ones do not repeat the
// first point.
struct ContourPolyline {
  std::vector<Vec2> points;
  bool closed = false;
};

class Template2D {
 public:
  // The iso-value parameter of the Wyvill kernel: g(t0) = 0.5.
  static double t0() { return std::sqrt(1.0 - std::pow(2.0, -1.0 / 3.0)); }

  Template2D() = default;
  // Sample, extract, measure, blur and store the grid. Throws blot::Error for an empty curve
  // or a curve whose zero set does not cross the grid.
  static Template2D build(const VariationalCurve& curve, const TemplateOptions& options = {});

  // f_C in [0, 1] at p (sketch frame); 0 outside the grid.
  double value(const Vec2& p) const;
  // Gradient of f_C (1/pixel); zero outside the grid and where f_C is saturated.
  Vec2 gradient(const Vec2& p) const;
  double valueAndGradient(const Vec2& p, Vec2& grad) const;
  // The reconstructed (blurred, bicubic) signed distance s (pixels, negative inside) and its
  // gradient; outside the grid the nearest grid value is returned with zero gradient.
  double signedDistance(const Vec2& p) const;
  double signedDistanceAndGradient(const Vec2& p, Vec2& grad) const;

  double radius() const { return radius_; }
  // The grid's box (nodes at lo + (i, j) * cellSize()).
  const Box2& gridBox() const { return box_; }
  // The box outside which f_C is 0 (the curve bounds grown by (1 - t0) R); inside gridBox().
  const Box2& support() const { return support_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cellSize() const { return cell_; }
  // The stored (blurred) signed distance at the grid nodes, row-major (j nx + i); exact near
  // the contour, where the blur is faded out.
  const std::vector<double>& nodeValues() const { return s_; }
  // The zero contour of the variational curve, as extracted by marching squares.
  const std::vector<ContourPolyline>& contours() const { return contours_; }
  // Largest interior depth of the unblurred distance (pixels) and build time (milliseconds).
  double maxInteriorDistance() const { return max_inside_; }
  double buildMilliseconds() const { return build_ms_; }

 private:
  Box2 box_, support_;
  int nx_ = 0, ny_ = 0;
  double cell_ = 1, radius_ = 1;
  std::vector<double> s_;  // blurred signed distance at the nodes, row-major (j * nx + i)
  std::vector<ContourPolyline> contours_;
  double max_inside_ = 0;
  double build_ms_ = 0;
};

}  // namespace blot::blobtree
