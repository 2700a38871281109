// Ink strokes in the image plane and their output: SVG (DESIGN.md: one element per stroke, a
// `class` naming its kind, strokes ordered to cut pen-up travel so the file suits a pen
// plotter) and an anti-aliased PNG of the same strokes.
//
// Stylised strokes (Northrup & Markosian, NPAR 2000; ALGORITHMS.md §4.6) carry a width per
// point: the width by depth or tone, times a taper w(s) = min(1, s / Lt, (L - s) / Lt) at the
// ends of open strokes (Lt a fraction of the length L, never thinner than a floor). They are
// written as filled outlines: each point is offset by +-(w_i / 2) b_i / max(b_i . n_i, 0.5),
// where b_i bisects the normals of the two segments meeting there (the angled bisector keeps
// the width across a joint; the mitre is clamped at 0.5). Strokes of constant width stay
// polylines with a round pen.
#pragma once

#include <string>
#include <vector>

#include "blot/blobtree/vec2.h"
#include "blot/render/image.h"

namespace blot::npr {

using blobtree::Vec2;

struct Stroke {
  std::vector<Vec2> points;  // window pixels (x right, y down)
  std::string kind;          // "silhouette", "crease", "feature" (a relief's design lines), "hatch", "stipple"
  double width = 1.5;        // pixels
  bool closed = false;
  std::vector<double> widths;  // per point (pixels), or empty for the constant width

  double widthAt(std::size_t i) const { return widths.empty() ? width : widths[i]; }
};

// Thins the ends of an open stroke over `fraction` (0 .. 0.5) of its screen length, down to
// `minRatio` of the width at the tip; closed strokes and fraction 0 are left alone.
void taper(Stroke& stroke, double fraction, double minRatio = 0.15);

// The filled outline of a width-varying stroke (angled bisectors, see above): for an open
// stroke one ring (the left side forwards, the right side back); for a closed one the left
// ring and then the right ring reversed, so a nonzero fill leaves the inside empty.
std::vector<std::vector<Vec2>> strokeOutline(const Stroke& stroke);

// Reorders (and reverses) strokes by greedy nearest next start from the pen's position, so a
// plotter's pen-up travel is short. Deterministic.
void orderForPlotting(std::vector<Stroke>& strokes);
// Total pen-up travel in pixels from (0, 0) through the strokes in order.
double penUpTravel(const std::vector<Stroke>& strokes);

// An SVG document of the strokes on a white page of width x height pixels.
std::string toSvg(const std::vector<Stroke>& strokes, int width, int height);
// The strokes drawn in black on white, anti-aliased (coverage from the distance to each
// segment), as a linear-light image for writePng.
render::Image rasterize(const std::vector<Stroke>& strokes, int width, int height);

}  // namespace blot::npr
