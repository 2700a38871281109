// Interior strokes: short hatching strokes at particles chosen by their tone, drawn along a
// principal curvature direction (seed paper §5; ALGORITHMS.md §4.5, curvature after
// Goldman, CAGD 22(7) 2005). With g = grad f and H the Hessian, n = -g/|g|, P = I - n n^T and
// the shape operator S = -P H P / |g| (the BlobTree's field grows inwards); the principal
// directions are the eigenvectors of S restricted to the tangent plane. Where the two
// curvatures are (nearly) equal — umbilics, like every point of a sphere — the direction
// falls back to the light's direction projected into the tangent plane.
//
// Selection: tone = 1 - max(0, n . l) for the key light l; a particle is hatched when a
// per-particle random number (from the seed) falls below tone^2 and the tone exceeds a
// threshold, so dark regions get dense strokes and lit ones none.
// Tracing: RK2 (midpoint) steps along the direction field, each point projected back onto
// the surface, the sign kept coherent with the previous step.
#pragma once

#include <cstdint>
#include <vector>

#include "blot/npr/field.h"
#include "blot/npr/particles.h"
#include "blot/npr/silhouette.h"

namespace blot::npr {

enum class HatchDirection : std::uint8_t { MaxCurvature, MinCurvature };

struct HatchOptions {
  Vec3 light{-0.5, 0.7, 0.55};  // towards the key light, world space (normalised on use)
  double toneThreshold = 0.35;  // no strokes where tone is below this
  double lengthPx = 14;         // stroke length on screen
  HatchDirection direction = HatchDirection::MaxCurvature;
  std::uint64_t seed = 1;
};

struct HatchStats {
  std::size_t candidates = 0, strokes = 0, umbilic = 0;
};

// The unit principal direction (of the larger or smaller curvature) at a surface point, and
// whether the point is (nearly) umbilic. `light` is the fallback there.
Vec3 principalDirection(const Field& field, const Vec3& p, HatchDirection which, const Vec3& light,
                        bool* umbilic = nullptr);

// Stipples: a dot at each particle facing the viewer whose per-particle random number (from
// the seed) falls below its darkness, tone^1.5 (tone as for hatching), above the threshold.
std::vector<Vec3> placeStipples(const std::vector<Particle>& particles, const sketch::View& view,
                                const HatchOptions& options);

// Hatching curves on the surface for the particles facing the viewer in `view`.
std::vector<SurfaceCurve> traceHatching(const Field& field, const std::vector<Particle>& particles,
                                        const sketch::View& view, const HatchOptions& options = {},
                                        HatchStats* stats = nullptr);

}  // namespace blot::npr
