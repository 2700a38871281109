// Interior strokes: short hatching strokes at particles chosen by a particle measure, drawn
// along a direction field on the surface (seed paper §5; ALGORITHMS.md §4.5, curvature after
// Goldman, CAGD 22(7) 2005).
//
// Measures (each in [0, 1], 1 = most ink), for the particles facing the viewer:
//   tone        1 - max(0, n . l) for the key light l (lighting);
//   curvature   |mean curvature| over its 90th percentile among those particles, clamped;
//   depth       1 at the nearest particle to the eye, 0 at the farthest (distance to viewer);
//   silhouette  1 - |n . v| (the angle to the silhouette: 1 on the contour, 0 face-on).
// A particle whose measure m exceeds the threshold gets a stroke when a per-particle random
// number (from the seed) falls below m^2, so strokes are dense where m is large; with cross
// hatching, particles with m above the cross threshold get a second stroke across the first.
//
// Directions: with g = grad f and H the Hessian, n = -g/|g|, P = I - n n^T and the shape
// operator S = -P H P / |g| (the BlobTree's field grows inwards); the principal directions
// are the eigenvectors of S restricted to the tangent plane. Where the two curvatures are
// (nearly) equal — umbilics, like every point of a sphere — the direction falls back to the
// light's direction projected into the tangent plane. The contour direction is n x v, the
// direction a silhouette through the point would take. Strokes are traced by RK2 (midpoint)
// steps along the direction field, each point projected back onto the surface and the sign
// kept coherent, so they curve as the field's lines of curvature do.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "blot/npr/field.h"
#include "blot/npr/particles.h"
#include "blot/npr/silhouette.h"

namespace blot::npr {

enum class HatchDirection : std::uint8_t { MaxCurvature, MinCurvature, Contour };
enum class HatchMeasure : std::uint8_t { Tone, Curvature, Depth, Silhouette };

// Names as in scene styles and on the command line: "max", "min", "contour"; "tone",
// "curvature", "depth", "silhouette". The parsers throw blot::Error for anything else.
std::string toString(HatchDirection d);
std::string toString(HatchMeasure m);
HatchDirection parseHatchDirection(const std::string& s);
HatchMeasure parseHatchMeasure(const std::string& s);

struct HatchOptions {
  Vec3 light{-0.5, 0.7, 0.55};  // towards the key light, world space (normalised on use)
  HatchMeasure measure = HatchMeasure::Tone;
  double threshold = 0.35;      // no strokes where the measure is below this
  double lengthPx = 14;         // stroke length on screen
  HatchDirection direction = HatchDirection::MaxCurvature;
  bool crossHatch = false;      // a second stroke across the first where the measure is high
  double crossThreshold = 0.75;
  std::uint64_t seed = 1;
};

struct HatchStats {
  std::size_t candidates = 0, strokes = 0, crossStrokes = 0, umbilic = 0;
};

// The unit principal direction (of the larger or smaller curvature) at a surface point, and
// whether the point is (nearly) umbilic. `light` is the fallback there. `which` must be
// MaxCurvature or MinCurvature.
Vec3 principalDirection(const Field& field, const Vec3& p, HatchDirection which, const Vec3& light,
                        bool* umbilic = nullptr);
// Mean curvature (Goldman): K_M = (g^T H g - |g|^2 tr H) / (2 |g|^3), positive on a sphere
// (the BlobTree's field grows inwards).
double meanCurvature(const Field& field, const Vec3& p);

// The measure of every particle (see above); particles facing away from the viewer get -1.
std::vector<double> particleMeasures(const Field& field, const std::vector<Particle>& particles,
                                     const view::View& view, HatchMeasure measure, const Vec3& light);

// Stipples: a dot at each particle facing the viewer whose per-particle random number (from
// the seed) falls below m^1.5 for its measure m, above the threshold.
std::vector<Vec3> placeStipples(const Field& field, const std::vector<Particle>& particles,
                                const view::View& view, const HatchOptions& options);

// Hatching curves on the surface for the particles facing the viewer in `view`.
std::vector<SurfaceCurve> traceHatching(const Field& field, const std::vector<Particle>& particles,
                                        const view::View& view, const HatchOptions& options = {},
                                        HatchStats* stats = nullptr);

}  // namespace blot::npr
