// The patch primitive's field (patch.h): a trimmed bicubic B-spline surface as a thin shell,
// a bounded field like the relief's (relief_primitive.h), so it blends, cuts, meshes and ray
// traces like the other primitives. With (u*, v*) the surface's closest point to p:
//
//   e  = (p - S(u*, v*)) . n, the signed distance to the surface (n its unit normal);
//   s  = max(s_trim(u*, v*), m - b(u*, v*)), the trim region's signed distance in (u, v)
//        (negative inside), raised near the domain's border b so that the shell closes
//        before the surface ends (m = (1 - t0) R + t);
//   d  = |(max(0, s + t/2), e)| - t/2, the distance to the shell: the mid-surface over the
//        trim region shrunk by t/2, grown by a ball of radius t/2 (a rounded rim);
//   f  = g(clamp(t0 + d / R, 0, 1)).
//
// The closest point comes from Newton's method on |S - p|^2 started at the parameters of the
// nearest of a dense set of surface samples, kept per node of a grid over the shell's reach:
// the shell is thin beside the surface's curvature, so the foot found is the closest one.
// Thread-safety: immutable after construction.
#pragma once

#include <cstdint>
#include <vector>

#include "blot/blobtree/patch.h"
#include "sketch_primitive.h"

namespace blot::blobtree::detail {

class PatchPrimitive final : public PlanarField {
 public:
  // Throws blot::Error for an unusable surface (bad net, trim outside the domain).
  explicit PatchPrimitive(const Node& n);
  double value(const Vec3& p, Vec3* grad) const override;
  // Per point in double (the closest-point search does not vectorise well), rounded to float.
  void evaluateBatch(const double* A, const double* b, const PlanarBatch& batch) const override;
  // 0 where the box meets no cell the shell can reach (the occupancy grid), else the value
  // at the centre widened by the Lipschitz bound.
  void range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const override;
  Box3 bounds() const override { return bounds_; }
  double lipschitz() const override { return lipschitz_; }
  const BSplineSurface& surface() const { return surf_; }
  // The trim region's signed distance s at (u, v) as the field uses it, with its gradient.
  double trimDistance(const Vec2& uv, Vec2* grad) const;

 private:
  // The parameters to start the closest-point search from at p; false when p is farther
  // from the surface than the shell reaches.
  bool guess(const Vec3& p, Vec2& uv) const;

  BSplineSurface surf_;
  std::vector<std::vector<Vec2>> trim_;
  Kernel kernel_;
  double R_ = 1, t0_ = 0.5, half_ = 0.025, reach_ = 0, margin_ = 0;
  // The guess grid: node (i, j, k) at lo + cell (i, j, k); uv NaN where no sample is near.
  // The occupancy grid: cells of kOccupancyCells guess cells from lo, 1 where the shell may be.
  Vec3 glo_;
  double cell_ = 1;
  int gn_[3] = {0, 0, 0}, on_[3] = {0, 0, 0};
  std::vector<float> gu_, gv_;
  std::vector<std::uint8_t> occupied_;
  Box3 bounds_;
  double lipschitz_ = 0;
};

}  // namespace blot::blobtree::detail
