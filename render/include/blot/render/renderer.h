// The ray-traced renderer (Embree 3): images of a scene's mesh, or of its exact field, with
// the scene's camera and lights; and picking for the app.
//
// Two geometry paths share one camera (view::ViewRays, so pixels mean the same as in the
// sketcher) and one shading model:
//   mesh   the polygonizer's mesh as an Embree triangle geometry; normals and colours are
//          the mesh's per-vertex ones (from the field's gradient and colour), interpolated.
//   exact  Embree user geometry whose leaves are the primitives' world boxes: the BVH finds
//          where a ray first enters a primitive's support; from there the field is sphere
//          traced with the tree's Lipschitz bound L over the ray's part (a step of
//          (0.5 - f) / L cannot cross the surface) in batches of rays, only through the cells
//          of a surface band (view/surface_band.h: where interval arithmetic cannot rule the
//          surface out) and with steps of at least half a pixel's footprint, and the crossing
//          is refined by bisection to a hundredth of it. Normals and colours come from the
//          field at the hit.
//
// Shading: per light (scene "lights", or a default key/fill/rim set placed relative to the
// camera) Lambert diffuse and Blinn-Phong specular, hard shadows by occlusion rays, ambient
// light scaled by ambient occlusion (cosine-weighted hemisphere rays), a vertical background
// gradient. Colours are linear; PNG output is sRGB-encoded. Tiles of 16x16 pixels render in
// parallel with TBB; results do not depend on the thread count (per-pixel random streams).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesh.h"
#include "blot/render/image.h"
#include "blot/view/view.h"

namespace blot::render {

struct Light {
  Vec3 direction{0, 0, 1};  // towards the light (normalised on use)
  Vec3 color{1, 1, 1};      // linear RGB
  double intensity = 1;
  bool shadows = true;
};

// Lights from a scene's "lights" value: null (the default set, see defaultLights) or an
// array of {"direction": [x, y, z], "color": [r, g, b], "intensity": k, "shadows": bool,
// "space": "world" | "camera"}. Camera-space directions are x right, y up, z towards the
// viewer. Throws blot::Error at the offending value (`file` names it).
std::vector<Light> readLights(const json::Value& lights, const blobtree::Camera& camera,
                              const std::string& file = "<scene>");
// Key light from the upper left, a weaker fill from the right, a rim light from behind.
std::vector<Light> defaultLights(const blobtree::Camera& camera);

struct RenderOptions {
  int width = 800, height = 600;
  bool exact = false;           // exact field instead of the mesh
  int meshResolution = 192;     // mesh path: cells along the longest side of the bounds
  // Exact path: cells along the bounds' longest side of the grid that tells where the surface
  // can be (view/surface_band.h; rays march only there); 0 picks one from the image size.
  int bandCells = 0;
  bool shadows = true;
  int aoSamples = 8;            // 0 disables ambient occlusion
  double aoRadius = 0;          // world units; 0 picks 15% of the scene's bounding diagonal
  int supersample = 1;          // N x N samples per pixel
  Vec3 backgroundTop{0.82, 0.86, 0.92}, backgroundBottom{0.55, 0.58, 0.63};  // linear; equal: flat
  // A transparent background: Image::alpha holds each pixel's coverage (antialiased by the
  // supersampling) and the colour only the surface's.
  bool transparent = false;
  // Fill Image::depth and Image::normal (the nearest surface sample of each pixel).
  bool passes = false;
  std::uint64_t seed = 1;       // ambient-occlusion sampling
  // Called with the fraction of tiles done (0..1); returning false cancels (blot::Error).
  std::function<bool(double)> progress;
};

struct RenderStats {
  std::uint64_t primaryRays = 0, shadowRays = 0, aoRays = 0;
  std::uint64_t fieldSamples = 0;  // exact path: field evaluations while tracing
  double buildSeconds = 0, renderSeconds = 0;
};

// What is under a pixel.
struct Pick {
  bool hit = false;
  Vec3 point, normal;                            // world space; normal faces the viewer
  double distance = 0;                           // along the ray
  blobtree::NodeId primitive = blobtree::kNoNode;  // the primitive that contributes most there
};

class Renderer {
 public:
  // Builds the Embree scene (the mesh, or the exact field's leaves) for the tree. Throws
  // blot::Error (with Embree's message for device errors).
  // The renderer refers to the tree (picking evaluates it), which must outlive it.
  Renderer(const blobtree::Tree& tree, const RenderOptions& options);
  Renderer(const blobtree::Tree&& tree, const RenderOptions& options) = delete;
  // The mesh path over a mesh already made for this tree (the modeler's worker's): no meshing.
  // Null meshes the tree as the other constructor does.
  Renderer(const blobtree::Tree& tree, std::shared_ptr<const polygonize::Mesh> mesh, const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  Image render(const view::View& view, const std::vector<Light>& lights);
  Pick pick(const view::View& view, double px, double py) const;
  // The first surface hit along a ray (no shading); nothing if it misses.
  std::optional<Pick> trace(const view::Ray& ray) const;
  // Whether the surface crosses each ray within (0, lengths[i]] (ray directions are unit
  // vectors): shadow and hidden-line tests in batches (the exact path advances a batch
  // together, so large batches are much faster than single rays). Thread-safe.
  std::vector<char> occluded(const std::vector<view::Ray>& rays, const std::vector<double>& lengths) const;

  // Throughput probe for benchmarks (mesh path): one primary ray per pixel centre, traced in
  // 4x4 packets, and with `shadowTo` one shadow ray per hit towards that direction. Returns
  // the number of primary hits; `shadowRays` receives the number of shadow rays cast.
  std::uint64_t castRays(const view::View& view, const Vec3* shadowTo = nullptr,
                         std::uint64_t* shadowRays = nullptr) const;

  const RenderStats& stats() const { return stats_; }
  std::size_t triangleCount() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  RenderStats stats_;
};

// The camera-space depths that the scene's bounds span in a view (its near side clamped to
// the eye): the range a depth pass is written over, the same for every frame of a scene
// whose bounds do not change.
std::pair<double, double> depthRange(const blobtree::Box3& bounds, const view::View& view);

// Renders a scene with its own camera and lights: the `blot render` command.
Image renderScene(const blobtree::Scene& scene, const RenderOptions& options, RenderStats* stats = nullptr,
                  const std::string& file = "<scene>");

}  // namespace blot::render
