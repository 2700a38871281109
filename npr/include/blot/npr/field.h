// The field as the pen-and-ink renderer sees it: a black box that answers value and gradient
// at points, with the Hessian from differences of gradients (seed paper §5: the renderer
// works on any field, not only BlobTrees). Single points are answered in double precision by
// the reference evaluator (the silhouette corrector needs it); batches go through the
// compiled program. Thread-safe.
#pragma once

#include <span>

#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/math.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"

namespace blot::npr {

using blobtree::Box3;
using blobtree::Mat3;
using blobtree::Vec3;

class Field {
 public:
  static constexpr double kIso = 0.5;

  // The tree must outlive the field.
  explicit Field(const blobtree::Tree& tree);
  Field(const blobtree::Tree&&) = delete;

  double value(const Vec3& p) const { return ref_.value(p); }
  // Value and gradient (the gradient points into the solid: the field grows inwards).
  double valueAndGradient(const Vec3& p, Vec3& g) const;
  // Symmetrised central differences of the gradient with step h (gradients from the compiled
  // program, in float; h of about 1e-4 x size() suits them).
  Mat3 hessian(const Vec3& p, double h) const;
  // Batch values (float precision) at many points.
  void values(std::span<const Vec3> p, std::span<double> out) const;
  // Batch values and gradients (float precision, in parallel).
  void valuesAndGradients(std::span<const Vec3> p, std::span<double> v, std::span<Vec3> g) const;

  const Box3& bounds() const { return bounds_; }
  // Bounding-box diagonal: the natural length scale for tolerances.
  double size() const { return size_; }
  const blobtree::Program& program() const { return program_; }

 private:
  blobtree::ReferenceEvaluator ref_;
  blobtree::Program program_;
  Box3 bounds_;
  double size_ = 1;
  // Batches of points go to the program as float offsets from this origin: 0 near the world's
  // origin, near the model far out (where world floats are coarse).
  Vec3 origin_{};
  blobtree::PointsSoA offsets(std::span<const Vec3> p, std::vector<float>& x, std::vector<float>& y,
                              std::vector<float>& z) const;
};

// Moves p onto the iso-surface by Newton steps along the gradient (p -= F g / |g|^2 with
// F = f - 0.5). Returns false if the gradient vanishes or it does not converge to `tol`.
bool projectToSurface(const Field& field, Vec3& p, double tol, int maxSteps = 30);
// The same for many points at once (batched evaluations); ok[i] says whether point i
// converged to `tol`. Outward unit normals at the results go to `normals` when given.
void projectToSurface(const Field& field, std::vector<Vec3>& p, std::vector<char>& ok, double tol, int maxSteps = 8,
                      std::vector<Vec3>* normals = nullptr);

}  // namespace blot::npr
