// Hidden-line removal for pen-and-ink strokes, the two methods of the seed paper §5 (and of
// Foster et al., EG 2005; ALGORITHMS.md §4.6), with a choice of surface for the accurate one:
//
//  ray casting, mesh   a ray from the eye towards the point, against the polygonizer's mesh
//                      (Embree): the point is visible when the first hit is not in front of
//                      it by more than the bias. Fast and accurate to the mesh (a fraction of
//                      a cell): the default.
//  ray casting, field  the same ray sphere-traced on the exact field (Lipschitz steps, then
//                      bisection of the crossing: the renderer's exact path). Accurate to the
//                      field itself, so thin parts and fine blends the mesh misses still hide
//                      what is behind them; several times slower.
//  surfels             every particle is splatted into a depth buffer as a disc tangent to the
//                      surface, of radius 1.2 sigma (the covering radius of the particles'
//                      hexagonal packing is sigma kHexSpacing / sqrt 3 = 1.03 sigma); a point is
//                      visible when it is no deeper than the buffer at its pixel, plus a bias
//                      of the disc radius (a disc tangent at a nearby point lies in front of
//                      the surface by up to that much where the surface curves away). No mesh
//                      is needed and the cost is one pass over the particles, but the bias lets
//                      lines just behind a surface show through, and wherever the particles
//                      leave a gap (edge-on regions, too few particles) hidden lines show.
//
// Every method first moves the point `biasPx` pixels towards the eye: silhouette points graze
// the surface, and a curve on the surface must not hide itself.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "blot/npr/particles.h"
#include "blot/render/renderer.h"
#include "blot/view/view.h"

namespace blot::npr {

enum class HiddenLineMethod : std::uint8_t { RayMesh, RayField, Surfels };

// "mesh", "field", "surfels"; parseHiddenLineMethod throws blot::Error for anything else.
std::string toString(HiddenLineMethod m);
HiddenLineMethod parseHiddenLineMethod(const std::string& s);

struct VisibilityOptions {
  HiddenLineMethod method = HiddenLineMethod::RayMesh;
  double biasPx = 2.0;         // pixels towards the eye before testing
  double surfelRadius = 1.2;   // disc radius in units of the particle's sigma
};

// Answers whether surface points are seen from a view. Built once per drawing; visible() is
// thread-safe.
class Visibility {
 public:
  // `meshTracer` (a mesh-path renderer of the same tree, which must outlive this) answers the
  // mesh method; the field method builds an exact-path renderer of `tree`; the surfel method
  // splats `particles` (it throws blot::Error when there are none).
  Visibility(const blobtree::Tree& tree, const view::View& view, const render::Renderer* meshTracer,
             const std::vector<Particle>& particles, const VisibilityOptions& options);
  ~Visibility();
  Visibility(const Visibility&) = delete;
  Visibility& operator=(const Visibility&) = delete;

  bool visible(const Vec3& p) const;
  // Many points at once (in parallel, and batched for the ray methods: the exact field's
  // tracer advances a batch of rays together).
  std::vector<char> visible(const std::vector<Vec3>& points) const;

  const view::ViewRays& rays() const { return rays_; }
  HiddenLineMethod method() const { return options_.method; }
  // Surfel method: the fraction of depth-buffer pixels some disc covers (0 otherwise).
  double surfelCoverage() const;

 private:
  // The ray from the eye (orthographic: from in front of p along the view) towards p, and
  // the length within which a hit hides p.
  view::Ray rayTo(const Vec3& p, double& length) const;
  void rayVisible(const render::Renderer& tracer, const Vec3* p, std::size_t n, char* out) const;
  bool surfelVisible(const Vec3& p) const;
  double depth(const Vec3& p) const;  // along the view direction from the eye

  view::ViewRays rays_;
  VisibilityOptions options_;
  const render::Renderer* mesh_ = nullptr;
  std::unique_ptr<render::Renderer> exact_;
  // Surfels: per pixel, the nearest disc depth and the bias that disc asks for.
  int width_ = 0, height_ = 0;
  std::vector<float> depth_, bias_;
};

}  // namespace blot::npr
