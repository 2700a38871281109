// Smooth surfaces fitted to 3D strokes (seed 001, "From Sketches to 3D Models", §4): a
// uniform bicubic B-spline surface, which is a network of bicubic Bézier patches joined with
// C2 (so C1) continuity across every interior patch boundary.
//
// The surface S(u, v) has rows x cols control points P[r][c] (row r along v, column c along
// u) and knots spaced span_u along u and span_v along v, so its domain is
// [0, (cols - 3) span_u] x [0, (rows - 3) span_v] and it holds (cols - 3) x (rows - 3)
// patches. The parameters are world lengths when the spans are (the fitter lays them out on
// the strokes' principal plane), so a trim curve in (u, v) is measured in world units too.
#pragma once

#include <array>
#include <vector>

#include "blot/blobtree/math.h"
#include "blot/blobtree/vec2.h"

namespace blot::blobtree {

struct Node;

// A point of the surface with its first and second partial derivatives.
struct SurfaceJet {
  Vec3 p, du, dv, duu, duv, dvv;
};

// The closest point of the surface to a query point: its parameters, the point and the
// squared distance. `interior` is false when the search stopped on the domain's border.
struct SurfaceClosest {
  Vec2 uv;
  SurfaceJet jet;
  double dist2 = 0;
  bool interior = true;
};

class BSplineSurface {
 public:
  BSplineSurface() = default;
  // Throws blot::Error unless rows, cols >= 4, control.size() == rows * cols and the spans
  // are positive and finite.
  BSplineSurface(int rows, int cols, double span_u, double span_v, std::vector<Vec3> control);
  // The surface of a patch node (control, rows, cols, span_u, span_v).
  static BSplineSurface of(const Node& n);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  double spanU() const { return span_u_; }
  double spanV() const { return span_v_; }
  const std::vector<Vec3>& control() const { return control_; }
  const Vec3& at(int r, int c) const { return control_[std::size_t(r) * cols_ + c]; }
  Box2 domain() const { return {{0, 0}, {(cols_ - 3) * span_u_, (rows_ - 3) * span_v_}}; }

  // S and its derivatives at (u, v), clamped to the domain.
  SurfaceJet jet(const Vec2& uv) const;
  Vec3 point(const Vec2& uv) const { return jet(uv).p; }

  // The uniform cubic B-spline basis at local parameter t in [0, 1] of a span, and its first
  // and second derivatives (per unit of t).
  static void basis(double t, double b[4], double d1[4], double d2[4]);
  // The span index and local parameter of a domain coordinate (clamped).
  static int spanOf(double x, double span, int spans, double& t);

  // The closest surface point to p by Newton's method on |S(u, v) - p|^2 from `guess`,
  // staying in the domain (a step that leaves it is clipped, and a clipped coordinate whose
  // gradient still points out stays on the border).
  SurfaceClosest closest(const Vec3& p, Vec2 guess, int iterations = 12) const;

  // The Bézier form: one 4 x 4 control net per patch, patch (i, j) at index j * (cols - 3) + i
  // (i along u), net point (a, b) at index 4 b + a; patch (i, j) covers
  // u in [i span_u, (i + 1) span_u], v in [j span_v, (j + 1) span_v].
  std::vector<std::array<Vec3, 16>> bezierPatches() const;

 private:
  int rows_ = 0, cols_ = 0;
  double span_u_ = 1, span_v_ = 1;
  std::vector<Vec3> control_;
};

// A point of the bicubic Bézier patch with net `net` (index 4 b + a) at (s, t) in [0, 1]^2,
// and its partial derivatives per unit of s and t when asked.
Vec3 bezierPatchPoint(const std::array<Vec3, 16>& net, double s, double t, Vec3* ds = nullptr, Vec3* dt = nullptr);

// Signed distance from q to the region bounded by closed contours (even-odd: nested contours
// are holes), negative inside, with its gradient (unit length away from the nearest edge).
double contourSignedDistance(const std::vector<std::vector<Vec2>>& contours, const Vec2& q, Vec2* grad = nullptr);

}  // namespace blot::blobtree
