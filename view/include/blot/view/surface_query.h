// What is under the pen: where rays meet the model's surface, and which part of the model is
// at a point. One ray cast and one "which part" for the sketcher, the modeler's picking,
// crossing menu and surface strokes, and the renderer's exact path, so that they always agree.
//
// The ray cast is sphere tracing of the field (Hart, "Sphere tracing: a geometric method for
// the antialiased ray tracing of implicit surfaces", The Visual Computer 12(9), 1996): a field
// with Lipschitz bound L that is below the iso-value at a point cannot reach it within
// (iso - f) / L, so each ray advances by that much (at least `minStep`) until the field
// reaches the iso-value; the crossing is then bisected. Rays advance together in batches, so
// each step is one vectorised evaluation of the compiled program, and the bound is taken over
// the region each sixteenth of the batch's segments sweeps (far from most primitives it, and so
// the step, is much better than the whole field's). Unlike sampling at fixed steps, it cannot
// step over a thin part.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"
#include "blot/view/surface_band.h"
#include "blot/view/view.h"

namespace blot::view {

using blobtree::Box3;
using blobtree::NodeId;

struct TraceRay {
  Vec3 origin, dir;  // dir is a unit vector
  double tmin = 0, tmax = 0;
  // The ray's footprint (a pixel's width, world units) at t is width + spread * t. Features
  // thinner than half of it may be stepped over (they are below the image's resolution) and
  // hits are refined to a hundredth of it; 0 for both: the tracer's own minimum step, and
  // hits refined to float precision.
  double width = 0, spread = 0;
};

struct TraceHit {
  bool hit = false;
  double t = 0;
  Vec3 point, normal, color;  // normal (outward) and colour only when asked for
};

class FieldTracer {
 public:
  // The program must be compiled from `tree`; both must outlive the tracer. `bounds` is where
  // the field can reach the iso-value (rays are clipped to it).
  FieldTracer(const blobtree::Program& program, const blobtree::Tree& tree, const Box3& bounds, double minStep,
              double iso = 0.5)
      : program_(program), tree_(tree), index_(tree), bounds_(bounds), minStep_(minStep), iso_(iso) {}
  // Rays then march only the band's cells (built for this program, bounds and iso-value).
  void useBand(std::shared_ptr<const SurfaceBand> band) { band_ = std::move(band); }

  // Traces every ray within [tmin, tmax] clipped to the bounds. With wantSurface the hits get
  // the field's outward normal and colour. Returns the number of field samples.
  std::uint64_t trace(const std::vector<TraceRay>& rays, std::vector<TraceHit>& out, bool wantSurface) const;

 private:
  const blobtree::Program& program_;
  const blobtree::Tree& tree_;
  blobtree::LipschitzIndex index_;  // for the bounds per region
  Box3 bounds_;
  double minStep_, iso_;
  std::shared_ptr<const SurfaceBand> band_;
};

// The surface of a tree for rays from a view: the compiled program and its tracer, built once
// and asked many times (a query per tap, stroke sample or tile). The tree must outlive it.
class SurfaceQuery {
 public:
  // Throws blot::Error as Program::compile does. `iso` is the iso-value the rays look for.
  explicit SurfaceQuery(const blobtree::Tree& tree, double iso = 0.5);
  SurfaceQuery(const blobtree::Tree&& tree, double iso = 0.5) = delete;
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  // The first crossing along each ray over [0, inf) (or [tmin, tmax] for trace rays).
  std::vector<TraceHit> cast(const std::vector<Ray>& rays, bool wantSurface = false) const;
  std::vector<TraceHit> cast(const std::vector<TraceRay>& rays, bool wantSurface = false) const;
  // One ray: the distance along it to the surface, or nothing.
  std::optional<double> cast(const Ray& ray) const;

  const blobtree::Tree& tree() const { return tree_; }
  const blobtree::Program& program() const { return program_; }
  const Box3& bounds() const { return bounds_; }
  // The smallest step the tracer takes (a small fraction of the bounds' diagonal).
  double minStep() const { return minStep_; }

 private:
  const blobtree::Tree& tree_;
  blobtree::Program program_;
  Box3 bounds_;
  double minStep_ = 0;
  std::optional<FieldTracer> tracer_;  // none for an empty tree
};

// The primitive that contributes most to the field at p: each primitive's field pushed
// through the transforms and warps above it (its path from the root, each operator on the
// path keeping only that child: a one-child blend, union, CSG or Ricci node is the identity).
// Only primitives whose world bounds, grown by `slack`, hold p, and with `within` set only
// those in that subtree. kNoNode when none has a field there.
NodeId primitiveAt(const blobtree::Tree& tree, const Vec3& p, double slack = 0, NodeId within = blobtree::kNoNode);

// The top-level part at p: the child of a root union that holds primitiveAt(p) (the root
// itself when the root is not a union, or has a transform).
NodeId partAt(const blobtree::Tree& tree, const Vec3& p);

}  // namespace blot::view
