// The pen-and-ink pipeline (seed paper §5; ALGORITHMS.md §4): particles on the surface,
// silhouettes and creases traced on the field, interior strokes and stipples at particles
// chosen by a measure, hidden parts removed (ray casting against the mesh or the exact field,
// or a surfel depth buffer), stylised, projected to the image and ordered for a plotter.
// Each stage is timed.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "blot/blobtree/scene.h"
#include "blot/npr/creases.h"
#include "blot/npr/hatching.h"
#include "blot/npr/particles.h"
#include "blot/npr/silhouette.h"
#include "blot/npr/strokes.h"
#include "blot/npr/visibility.h"
#include "blot/polygonize/mesh.h"

namespace blot::npr {

// What scales a stroke's width point by point: nothing, the distance to the eye (near
// thicker), or the tone 1 - n . l under the key light (dark thicker).
enum class WidthBy : std::uint8_t { None, Depth, Tone };
std::string toString(WidthBy w);
WidthBy parseWidthBy(const std::string& s);  // "none", "depth", "tone"; throws blot::Error

struct StrokeStyle {
  double width = 1.5;        // pen width in pixels (silhouettes and creases)
  double hatchWidth = 0.6;   // hatching pen, in pen widths
  double stippleSize = 1.6;  // dot diameter, in pen widths
  double taper = 0.15;       // fraction of an open stroke's length over which each end thins (0..0.5)
  double taperMin = 0.15;    // the tip's width relative to the stroke's
  WidthBy widthBy = WidthBy::None;
  double widthMin = 0.5, widthMax = 1.5;  // the width factor's range under widthBy
};

struct InkOptions {
  int width = 800, height = 600;
  int meshResolution = 192;  // the mesh that seed and visibility rays are cast against
  StrokeStyle style;
  SilhouetteOptions silhouettes;
  // Surface particles (Witkin-Heckbert): those whose normal is within ~6 degrees of
  // perpendicular to the view seed silhouette traces. 0 disables them.
  std::size_t particles = 2000;
  bool creases = true;  // crease strokes (found near the particles; needs particles)
  CreaseOptions creaseOptions;
  // Interior strokes at particles chosen by a measure (needs particles); the key light is the
  // renderer's default camera-relative key light.
  bool hatching = true;
  HatchOptions hatchOptions;
  // Stipples: dots at particles chosen by the same measure (alone, or with hatching).
  bool stipples = false;
  std::uint64_t seed = 1;
  VisibilityOptions visibility;
  // Called with a stage name and the fraction of the drawing done (for a progress bar).
  std::function<void(const char* stage, double fraction)> progress;
};

// Reads a scene's `style` object (docs/scene-format.md, "Pen-and-ink style") over `options`;
// errors name the file, line and column of the offending value. A null style changes nothing.
void applyStyle(const json::Value& style, InkOptions& options, const std::string& file);

struct InkStats {
  SilhouetteStats silhouettes;
  ParticleStats particles;
  CreaseStats creases;
  HatchStats hatching;
  std::size_t stipples = 0;
  std::size_t particleCount = 0, particleSeeds = 0;
  std::size_t strokes = 0, hiddenPoints = 0, visiblePoints = 0;
  double meshSeconds = 0, particleSeconds = 0, silhouetteSeconds = 0, creaseSeconds = 0, hatchSeconds = 0,
         visibilitySeconds = 0, totalSeconds = 0;
};

struct InkDrawing {
  int width = 0, height = 0;
  std::vector<Stroke> strokes;
  InkStats stats;
};

// Draws the scene from its camera. Throws blot::Error.
InkDrawing drawInk(const blobtree::Scene& scene, const InkOptions& options);

// Drawings of one model from changing views, for a live preview: what depends only on the
// model (the mesh the visibility rays are cast against, the field, the surface particles, the
// reliefs' design lines, and the creases, traced with a step of a few pixels) is kept while
// the tree and the options it was made with stay the same, so that after a view change only
// the view's stages run: silhouette seeds and traces, hatching, hidden lines and the stroke
// layout. Creases are traced again when the view's pixel size at the model changes by more
// than 10 %. A drawing equals drawInk's for the same scene apart from that. Not thread-safe:
// one drawing at a time.
class InkSession {
 public:
  InkSession();
  ~InkSession();
  InkSession(const InkSession&) = delete;
  InkSession& operator=(const InkSession&) = delete;

  // As drawInk. `mesh`, when given, is a mesh of this very tree (the modeler's worker's) that
  // the visibility rays are cast against instead of meshing it again at the options'
  // resolution.
  InkDrawing draw(const blobtree::Scene& scene, const InkOptions& options,
                  std::shared_ptr<const polygonize::Mesh> mesh = nullptr);
  // Whether the last draw() kept the model's stages (and whether it kept the creases).
  bool keptModel() const { return keptModel_; }
  bool keptCreases() const { return keptCreases_; }

 private:
  struct Model;
  std::unique_ptr<Model> model_;
  bool keptModel_ = false, keptCreases_ = false;
};

// The visible runs of a surface curve, as image-plane strokes of the given kind and width;
// `widthScale` (optional) scales the width at each curve point.
std::vector<Stroke> visibleStrokes(const SurfaceCurve& curve, const Visibility& visibility, const std::string& kind,
                                   double width, std::size_t* hidden = nullptr,
                                   const std::function<double(const Vec3&)>& widthScale = {});

}  // namespace blot::npr
