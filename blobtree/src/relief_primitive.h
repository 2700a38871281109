// The relief primitive's field (relief.h): the height field φ over the region Ω as a thin
// shell, a bounded field like the sketch primitives' (ALGORITHMS.md §2), so it blends and cuts
// like them. In the plane frame (x, y in the plane, z towards the viewer who drew it):
//
//   s  = the region's smoothed signed distance (its template; negative in Ω);
//   e  = (z - φ(x, y)) / sqrt(1 + |∇φ|²), the distance to the height surface to first order;
//   d  = |(max(0, s + t/2), e)| - t/2, the distance to the shell: the mid-surface over Ω
//        shrunk by t/2, grown by a ball of radius t/2 (|e| - t/2 away from the rim);
//   f  = g(clamp(t0 + d / R, 0, 1)), so f = 0.5 on the shell's surface, 0 farther than
//        (1 - t0) R outside it, and the falloff is about R wide as for the sweep.
//
// The shell's rim is a half-cylinder of radius t/2 whose outer edge is the boundary curve
// (s = 0): the surface is smooth everywhere, so silhouettes run round the rim (a sharp rim
// would leave the pen-and-ink tracer a crease to jump across).
// Thread-safety: immutable after construction.
#pragma once

#include <memory>

#include "blot/blobtree/relief.h"
#include "sketch_primitive.h"

namespace blot::blobtree::detail {

// A thin shell's field (the relief's and the patch's), from s, the region's signed distance
// (negative inside), and e, the signed distance to the mid-surface: the distance to the shell
// with a rounded rim d = |(max(0, s + t/2), e)| - t/2 (the mid-surface over the region shrunk
// by t/2, grown by a ball of radius t/2, so the rim is a half-cylinder and silhouettes run
// smoothly round it), and f = g(clamp(t0 + d / R, 0, 1)). For the gradient,
// grad f = ds * grad s + de * grad e (both 0 where f is constant).
struct ShellField {
  double f = 0, ds = 0, de = 0;
};
ShellField shellField(Kernel kernel, double t0, double R, double half, double s, double e);
// A solid relief's field: the region {s < 0} times the height range [base, φ], its rim and
// edges rounded with radius r: with ez = max(e, base - z) (e the distance above the height
// surface), q = (s + r, ez + r), d = |max(q, 0)| + min(max(q), 0) - r (the rounded box's
// distance). de weighs grad ez: the top's grad e when `top`, else -e_z.
struct SolidField {
  double f = 0, ds = 0, de = 0;
  bool top = true;
};
SolidField solidField(Kernel kernel, double t0, double R, double r, double s, double e, double below);

class ReliefPrimitive final : public PlanarField {
 public:
  // Throws blot::Error (from the height field's build) for an unusable relief.
  explicit ReliefPrimitive(const Node& n);
  double value(const Vec3& p, Vec3* grad) const override;
  // In float over the batch, like the sketch primitives' (planar_batch.cpp).
  void evaluateBatch(const double* A, const double* b, const PlanarBatch& batch) const override;
  Box3 bounds() const override { return bounds_; }
  double lipschitz() const override { return lipschitz_; }
  const ReliefSurface& surface() const { return *surf_; }

 private:
  Kernel kernel_;
  friend struct ReliefBatchKernels;
  std::shared_ptr<const ReliefSurface> surf_;
  PaddedGrid region_, heights_;  // the region's signed distance and φ, for evaluateBatch
  Vec3 origin_, ex_, ey_, ez_;
  double R_ = 1, t0_ = 0.5, half_ = 0.02;
  bool solid_ = false;  // the solid down to the base plane z = -2 half_ (else the shell)
  Box3 bounds_;
  double lipschitz_ = 0;
};

}  // namespace blot::blobtree::detail
