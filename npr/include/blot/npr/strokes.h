// Ink strokes in the image plane and their output: SVG (DESIGN.md: one <polyline> per
// stroke, a `class` naming its kind, strokes ordered to cut pen-up travel so the file suits a
// pen plotter) and an anti-aliased PNG of the same strokes.
#pragma once

#include <string>
#include <vector>

#include "blot/blobtree/vec2.h"
#include "blot/render/image.h"

namespace blot::npr {

using blobtree::Vec2;

struct Stroke {
  std::vector<Vec2> points;  // window pixels (x right, y down)
  std::string kind;          // "silhouette", "crease", "hatch", "stipple"
  double width = 1.5;        // pixels
  bool closed = false;
};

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
