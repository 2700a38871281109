// Sphere tracing of an implicit field (Hart, "Sphere tracing: a geometric method for the
// antialiased ray tracing of implicit surfaces", The Visual Computer 12(9), 1996) for the
// exact render path. A field with Lipschitz bound L that is below the iso-value 0.5 at a point
// cannot reach it within (0.5 - f) / L, so each ray advances by that much (at least `minStep`)
// until the field reaches 0.5; the crossing is then bisected. Rays advance together in
// batches, so each step is one vectorised evaluation of the compiled program.
#pragma once

#include <cstdint>
#include <vector>

#include "blot/blobtree/program.h"

namespace blot::render {

using blobtree::Box3;
using blobtree::Vec3;

struct TraceRay {
  Vec3 origin, dir;     // dir is a unit vector
  double tmin = 0, tmax = 0;
};

struct TraceHit {
  bool hit = false;
  double t = 0;
  Vec3 point, normal, color;  // normal (outward) and colour only when asked for
};

class FieldTracer {
 public:
  // The tree gives Lipschitz bounds restricted to the region a batch of rays sweeps (the
  // box of its clipped segments): far from most primitives the bound, and so the step, is
  // much better than the whole field's.
  FieldTracer(const blobtree::Program& program, const blobtree::Tree& tree, const Box3& bounds, double minStep)
      : program_(program), tree_(tree), index_(tree), bounds_(bounds), minStep_(minStep) {}

  // Traces every ray within [tmin, tmax] clipped to the field's bounds. With wantSurface the
  // hits get the field's outward normal and colour. Returns the number of field samples.
  std::uint64_t trace(const std::vector<TraceRay>& rays, std::vector<TraceHit>& out, bool wantSurface) const;

 private:
  const blobtree::Program& program_;
  const blobtree::Tree& tree_;
  blobtree::LipschitzIndex index_;  // for the bounds per region
  Box3 bounds_;
  double minStep_;
};

}  // namespace blot::render
