// Silhouette curves of an implicit surface, traced on the surface itself (Bremer & Hughes,
// "Rapid approximate silhouette rendering of implicit surfaces", Implicit Surfaces '98;
// ALGORITHMS.md §4.3). With F = f - 0.5 and the silhouette function
//   G(x) = grad F(x) . (x - e)   (perspective, eye e)   or   grad F(x) . d   (orthographic),
// the silhouette is the curve F = G = 0. From a seed the curve is followed by a predictor
// step along t = grad F x grad G and a corrector x -= J^T (J J^T)^-1 [F; G], J = [grad F;
// grad G] (the minimum-norm Newton step onto both surfaces), halving the step where the
// tangent turns by more than ~15 degrees. A trace stops when it closes its loop, leaves the
// field's box, meets a singular point or reaches the step limit.
//
// Seeds come from surface particles whose normal is nearly perpendicular to the view (the
// seed paper's method), and from the image: rays through a coarse pixel grid find surface points; where a
// ray hits and its neighbour misses, or where n . v changes sign between neighbouring hits,
// a seed is projected onto F = G = 0. Seeds near an existing trace are skipped, so each
// curve is traced once.
#pragma once

#include <cstdint>
#include <vector>

#include "blot/npr/field.h"
#include "blot/render/renderer.h"
#include "blot/view/view.h"

namespace blot::npr {

// A curve on the surface (world space), in order; closed loops do not repeat their start.
struct SurfaceCurve {
  std::vector<Vec3> points;
  bool closed = false;
};

struct SilhouetteOptions {
  int seedSpacingPx = 4;      // pixel spacing of the seed rays
  double stepPx = 1.5;        // predictor step, in pixels on the view plane at the point
  int maxSteps = 20000;       // per trace
  double tolerance = 1e-7;    // corrector tolerance, relative to the field's size
};

struct SilhouetteStats {
  std::size_t seeds = 0, traces = 0, points = 0;
};

// Traces the silhouettes of the field seen in `view`. `tracer` casts the seed rays (any
// Renderer: mesh or exact). Deterministic.
// `extraSeeds` (surface points, e.g. particles near the contour) are tried before the seeds
// the rays find.
std::vector<SurfaceCurve> traceSilhouettes(const Field& field, const render::Renderer& tracer,
                                           const view::View& view, const SilhouetteOptions& options = {},
                                           SilhouetteStats* stats = nullptr,
                                           const std::vector<Vec3>& extraSeeds = {});

// Moves p onto F = G = 0 (the silhouette seen from `rays`' camera). False if it fails.
bool projectToSilhouette(const Field& field, const view::ViewRays& rays, Vec3& p, double tol, int maxSteps = 40);

}  // namespace blot::npr
