// The pen-and-ink pipeline (seed paper §5; ALGORITHMS.md §4): silhouettes traced on the
// field, hidden parts removed by casting rays against the surface, projected to the image
// and ordered for a plotter. Each stage is timed.
#pragma once

#include <string>
#include <vector>

#include "blot/blobtree/scene.h"
#include "blot/npr/creases.h"
#include "blot/npr/hatching.h"
#include "blot/npr/particles.h"
#include "blot/npr/silhouette.h"
#include "blot/npr/strokes.h"

namespace blot::npr {

struct InkOptions {
  int width = 800, height = 600;
  double strokeWidth = 1.5;   // pixels
  int meshResolution = 192;   // the mesh that seed and visibility rays are cast against
  SilhouetteOptions silhouettes;
  // Surface particles (Witkin-Heckbert): those whose normal is within ~6 degrees of
  // perpendicular to the view seed silhouette traces. 0 disables them.
  std::size_t particles = 2000;
  bool creases = true;  // crease strokes (found near the particles; needs particles)
  CreaseOptions creaseOptions;
  // Hatching at dark particles along the first principal direction (needs particles); the
  // key light is the renderer's default camera-relative key light. Strokes are thinner.
  bool hatching = true;
  HatchOptions hatchOptions;
  double hatchWidthFactor = 0.6;
  // Stipples: dots at dark particles (alone, or combined with hatching).
  bool stipples = false;
  double stippleWidthFactor = 1.6;  // dot diameter, in stroke widths
  std::uint64_t seed = 1;
  // Hidden-line removal by ray casting: a curve point is visible when nothing lies between
  // the eye and the point moved this many pixels towards the eye (silhouette points graze
  // the surface, and the mesh differs from the field by a fraction of a cell).
  double visibilityBiasPx = 2.0;
};

struct InkStats {
  SilhouetteStats silhouettes;
  ParticleStats particles;
  CreaseStats creases;
  HatchStats hatching;
  std::size_t stipples = 0;
  std::size_t particleCount = 0, particleSeeds = 0;
  std::size_t strokes = 0, hiddenPoints = 0, visiblePoints = 0;
  double meshSeconds = 0, particleSeconds = 0, silhouetteSeconds = 0, creaseSeconds = 0, hatchSeconds = 0, visibilitySeconds = 0, totalSeconds = 0;
};

struct InkDrawing {
  int width = 0, height = 0;
  std::vector<Stroke> strokes;
  InkStats stats;
};

// Draws the scene from its camera. Throws blot::Error.
InkDrawing drawInk(const blobtree::Scene& scene, const InkOptions& options);

// Whether a surface point is seen from `rays`' camera: nothing the tracer hits lies in front
// of it by more than biasPx pixels (hidden-line removal by ray casting).
bool pointVisible(const render::Renderer& tracer, const sketch::ViewRays& rays, const Vec3& p, double biasPx);

// The visible runs of a surface curve seen from `view`, as image-plane strokes.
std::vector<Stroke> visibleStrokes(const SurfaceCurve& curve, const render::Renderer& tracer,
                                   const sketch::View& view, double biasPx, const std::string& kind,
                                   double width, std::size_t* hidden = nullptr);

}  // namespace blot::npr
