// The sketch primitives of ShapeShop (Schmidt, Wyvill, Sousa & Jorge, "ShapeShop: sketch-
// based solid modeling with BlobTrees", SBIM 2005; Schmidt & Wyvill, "Generalized sweep
// templates for implicit modeling", GRAPHITE 2005): a closed 2D curve in a plane, made into a
// bounded 3D field. ALGORITHMS.md §2.2-2.5. The curve's bounded 2D template (template2d.h)
// supplies the smoothed signed distance s (negative inside) to the contour; R is the node's
// radius, g its kernel and t0 the kernel's iso radius (g(t0) = 0.5).
//
// Plane frame: (x, y) in the plane, z along x_axis x y_axis (towards the viewer).
//
//   inflation   g3 = D (2 Dmax - D) - (z / w)^2 with D = -s and Dmax = max D;
//               f = g(clamp((t0 R' - g3) / R', 0, 1)), R' = 2 Dmax R.
//               The surface is |z| = w sqrt(D (2 Dmax - D)): a disc of radius r gives the
//               sphere of radius r when w = 1, and grad g3 is horizontal where D = 0, so the
//               contour is exactly the silhouette seen along z. Near the contour the
//               falloff is about R wide, as for the other primitives.
//   sweep       dA = max(0, s + t0 R) (distance to the contour inset by t0 R) and
//               dz = max(0, |z| - (h/2 - t0 R)); f = g(max(dA, dz) / R) for sharp caps,
//               g(|(dA, dz)| / R) for round caps (distance to a product set, exact).
//               The surface spans |z| <= h/2: h is the slab's length.
//   revolution  f = f_C(sqrt(x^2 + z^2), y) about the plane's y axis, f_C = g(dA / R).
//               A curve on one side of the axis gives a toroidal solid; a curve crossing it
//               uses the template of the region united with its mirror image (even in x,
//               so the surface is smooth where it meets the axis): a spherical solid.
//
// A node's template and field object are built once per revision of the node and kept in its
// derived data (derived.h), shared by every program and evaluator made from the tree and its
// copies; moving the node keeps its template. Thread-safety: SketchPrimitive is immutable
// after construction.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "blot/blobtree/math.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/template2d.h"

namespace blot::blobtree::detail {

// Throws blot::Error unless the contours are simple and neither cross nor overlap one another
// (a contour drawn twice). `what` names them in the message ("hard_bumps[2].curve").
void checkContours(const std::vector<std::vector<Vec2>>& curve, const std::string& what = "");

// The template of a planar node's curve, from the node's derived data (built on first use).
// Throws blot::Error if it cannot be built.
std::shared_ptr<const Template2D> sketchTemplate(const Node& n);

// A batch of points for PlanarField::evaluateBatch, in the compiled program's current frame:
// point i is origin + (x[i], y[i], z[i]), i < m <= kPlanarBatch. Outputs: v, and the
// gradient in the frame's coordinates when gx is set.
inline constexpr std::size_t kPlanarBatch = 256;
struct PlanarBatch {
  const float *x, *y, *z;
  const double* origin;  // 3 values
  std::size_t m;
  float *v, *gx, *gy, *gz;
};

// A regular grid of values as floats, padded with a copy of the border nodes on every side,
// so that a Catmull-Rom stencil (grid_interp.h) never needs clamped indices: the batch
// kernels' form of a template or height field.
struct PaddedGrid {
  std::vector<float> v;  // (nx + 2) x (ny + 2), row-major; node (i, j) at (j + 1) stride + i + 1
  int nx = 0, ny = 0, stride = 0;
  double lox = 0, loy = 0, invCell = 1;  // grid coordinates are (p - lo) * invCell
  static PaddedGrid of(const std::vector<double>& nodes, int nx, int ny, const Box2& box, double cell);
};

// The field of a primitive defined in a plane (sketch primitives and reliefs), evaluated by
// the reference evaluator and the compiled program alike, in node-local coordinates.
class PlanarField {
 public:
  virtual ~PlanarField() = default;
  // The field at p; the gradient too when grad is not null.
  virtual double value(const Vec3& p, Vec3* grad) const = 0;
  // The field at a batch of points mapped to node-local coordinates by local = A p + b
  // (A row-major): what the compiled program calls, once per batch; in float, agreeing with
  // value() within float rounding.
  virtual void evaluateBatch(const double* A, const double* b, const PlanarBatch& batch) const = 0;
  // Bounds [lo, hi] of the field over the image of the box under local = A p + b (A
  // row-major), holding what value() and evaluateBatch() give there; hi is 0 only where both
  // give exactly 0. By default the value at the centre widened by the Lipschitz bound.
  virtual void range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const;
  // Node-local box outside which the field is 0.
  virtual Box3 bounds() const = 0;
  // Lipschitz bound of the field in node-local coordinates.
  virtual double lipschitz() const = 0;
};

// The centre of a box's image under local = A p + b (A row-major) and the half extents of that
// image's bounding box: what the interval bounds (PlanarField::range) start from.
void localBox(const double* A, const double* b, const Box3& box, Vec3& c, Vec3& h);

// The field of a planar node (isPlanarPrimitive), from the node's derived data (built on first
// use, then shared). Throws blot::Error as the constructors do.
std::shared_ptr<const PlanarField> planarField(const Node& n);

// The plane frame of a node: orthonormal x, y (Gram-Schmidt from plane_x, plane_y) and z.
void planeFrame(const Node& n, Vec3& ex, Vec3& ey, Vec3& ez);

class SketchPrimitive final : public PlanarField {
 public:
  // Throws blot::Error (from the template build) for a curve that has no interior.
  explicit SketchPrimitive(const Node& n);

  // The field at p (node-local coordinates); the gradient too when grad is not null.
  double value(const Vec3& p, Vec3* grad) const override;
  // In float, vectorised over the batch: the map to plane coordinates (in double), the
  // template's bicubic look-up, the primitive's formula and kernel (planar_batch.cpp).
  void evaluateBatch(const double* A, const double* b, const PlanarBatch& batch) const override;
  // From bounds on the template's distance and on z over the box, through the formula: as
  // tight as the points' and segments' bounds, and 0 wherever the support ends.
  void range(const double* A, const double* b, const Box3& box, double& lo, double& hi) const override;
  Box3 bounds() const override { return bounds_; }
  double lipschitz() const override { return lipschitz_; }
  const Template2D& shape() const { return *tpl_; }

 private:
  // The kernel g at t in [0, 1] and its derivative dg/dt.
  double kernel(double t, double& dgdt) const;
  friend struct SketchBatchKernels;

  NodeType type_;
  Kernel kernel_;
  std::shared_ptr<const Template2D> tpl_;
  PaddedGrid grid_;  // the template's signed distance, for evaluateBatch
  Vec3 origin_, ex_, ey_, ez_;
  double R_ = 1, t0_ = 0.5;
  double width_ = 1, half_ = 0.5, dmax_ = 1, Rp_ = 1;
  bool round_ = true;
  double side_ = 1;  // revolution: +1 curve at x >= 0 (or mirrored), -1 curve at x <= 0
  Box3 bounds_;
  double lipschitz_ = 0;
};

}  // namespace blot::blobtree::detail
