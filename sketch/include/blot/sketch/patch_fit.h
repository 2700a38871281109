// Fitting a smooth surface to a group of 3D strokes (seed 001, "From Sketches to 3D Models",
// §4): a uniform bicubic B-spline surface (patch.h: Bézier patches joined C2) by least
// squares on the strokes' samples plus a thin-plate smoothness term on the control net, with
// parameter correction (each sample re-projected to its closest surface point, then a refit),
// and a network that grows until the fit is within tolerance (adaptive fitting). The
// parameters start on the group's principal plane, so (u, v) are world lengths; the trim
// region is the samples' parameter hull grown by the buffer.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/patch.h"

namespace blot::sketch {

struct PatchFitOptions {
  double tolerance = 0;      // the largest sample distance accepted; 0: 0.5 % of the group's size
  double smoothness = 1e-7;  // the thin-plate term's weight (per size^4), relative to the data term
  int maxSpans = 12;         // knot spans per direction at most
  int corrections = 3;       // parameter-correction rounds at the final network
  double trimGrowth = 0;     // the trim region: the samples' hull grown by this (the buffer)
  double border = 0;         // room between the trim region and the domain's border (the shell's reach)
  double degenerate = 0;     // a group whose samples all lie within this of a line stays tubes
};

struct PatchFit {
  blobtree::BSplineSurface surface;
  std::vector<blobtree::Vec2> trim;  // a closed convex contour in (u, v)
  std::vector<blobtree::Vec2> params;  // each sample's (u, v), in stroke order
  std::vector<std::vector<blobtree::Vec3>> strokes;  // the strokes as given
  double rmsError = 0, maxError = 0;   // sample distances to the surface
  int spansU = 0, spansV = 0;
};

// The fit, or nullopt with the reason in `why` for a degenerate group (fewer than two
// strokes, too few samples, samples within `degenerate` of a line). Strokes are ordered
// points; long ones are subsampled to at most 400 points.
std::optional<PatchFit> fitPatch(const std::vector<std::vector<blobtree::Vec3>>& strokes, const PatchFitOptions& options,
                                 std::string* why = nullptr);

// The options for strokes that make a shell `thickness` thick with support radius `radius`
// (kernel k) and a buffer zone `buffer`: the trim grown by the buffer, the domain leaving
// room for the shell to close inside its border, strokes within the buffer of a line refused.
PatchFitOptions shellFitOptions(double thickness, double radius, double buffer,
                                blobtree::Kernel k = blobtree::Kernel::Wyvill);

// A patch node for a fit: the net, spans, trim and strokes, with the shell's thickness and radius.
blobtree::Node patchNode(const PatchFit& fit, double thickness, double radius);

// The convex hull of points (counter-clockwise, no repeated or collinear points), and a
// convex contour grown by r (its corners rounded with arcs of at most 15 degrees).
std::vector<blobtree::Vec2> convexHull(std::vector<blobtree::Vec2> points);
std::vector<blobtree::Vec2> grownConvex(const std::vector<blobtree::Vec2>& hull, double r);

}  // namespace blot::sketch
