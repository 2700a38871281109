// Creases and abrupt blends, found and traced with the field as a black box (ALGORITHMS.md
// §4.4; seed paper §5). A crease is where the surface normal jumps: CSG unions,
// intersections and differences make them, smooth blends do not.
//
//   detect   around each particle, pairs of surface points a little way off on either side
//            (four tangent directions) whose normals differ by more than `angle`;
//   locate   bisection between the two sides, each midpoint projected onto the surface, to
//            the point where the normal switches from one side's to the other's;
//   trace    step along t = n1 x n2 (the normals just either side), project onto the surface
//            and locate the crease again across the step; stop where the normals' angle falls
//            below the threshold (the crease ends), on closing the loop, or at the step limit.
#pragma once

#include <vector>

#include "blot/npr/field.h"
#include "blot/npr/particles.h"
#include "blot/npr/silhouette.h"

namespace blot::npr {

struct CreaseOptions {
  double angleDegrees = 30;  // normal change that marks a crease
  double stepPx = 2.0;       // trace step in pixels on the view plane
  int maxSteps = 5000;
};

struct CreaseStats {
  std::size_t candidates = 0, traces = 0, points = 0;
};

// Crease curves on the surface near the given particles. `view` sets the trace step.
// `known`: creases already traced on this surface (kept from a drawing of the model before an
// edit elsewhere): they lead the result, and particles within their reach are not searched;
// with `searchIn`, only particles in that box are (the region an edit changed: elsewhere the
// earlier search already found every crease, which `known` holds).
std::vector<SurfaceCurve> traceCreases(const Field& field, const std::vector<Particle>& particles,
                                       const view::View& view, const CreaseOptions& options = {},
                                       CreaseStats* stats = nullptr, const std::vector<SurfaceCurve>& known = {},
                                       const Box3* searchIn = nullptr);

// The design lines of the tree's reliefs (blobtree/relief.h): their feature lines and hard
// bumps' rims, which the person drew as creases, laid on both sheets of each relief's shell in
// world space (the hidden-line pass keeps the visible sheet). The field's own creases are not
// enough there: a feature line is a crease of the height field one grid cell wide, which the
// shell's smooth reconstruction rounds below the detector's angle. Reliefs under a twist,
// taper or bend are skipped.
std::vector<SurfaceCurve> reliefDesignLines(const blobtree::Tree& tree);

}  // namespace blot::npr
