// Relief regions (seed 000: RegionSketch, "sketch-based modeling with Poisson vector graphics
// ... of height fields"): a region Ω sketched in one view, with holes, becomes the height field
// φ of a Poisson problem
//
//     -Δφ = f in Ω,   φ = g on ∂Ω,
//
// whose right-hand side f the detail strokes edit: soft bump regions set their own f, hard
// bump regions add an inner constant q and an opposite constant in a narrow rim band (zero net
// Laplacian, so the surface outside them does not move), feature lines add p on the line and
// the opposite at distance γ on both sides (a crease), refine curves set the boundary heights g.
// Sign convention: f > 0 raises φ towards the viewer (the paper's "the sign picks bump or
// dent"); all of f, q, p are in units of the region's size S (half the larger side of the
// boundary's box), so a relief looks the same at any scale: a disc of radius S with f = 1 is
// the paraboloid φ = S (1 - r²/S²) / 4.
//
// Discretisation: the nodes of the boundary's 2D template grid (template2d.h: its signed
// distance s < 0 is Ω, so holes and pieces come from the same sketch machinery as the other
// planar primitives), the 5-point Laplacian with the boundary placed between nodes
// (poisson2d.h). The factorisation depends only on the boundary curve, grid and radius, so it is
// kept with the node (its derived data, node.h DerivedData) across edits of the rest: changing
// f, bumps, lines or boundary heights re-solves only.
//
// As a BlobTree primitive the height field is a thin shell |z - φ(x, y)| <= t/2 over Ω
// (detail in ../src/relief_primitive.h), so it blends, cuts and renders like the rest.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/template2d.h"

namespace blot::blobtree {

struct ReliefStats {
  std::size_t unknowns = 0;   // inside nodes (the "vertices" of the height field)
  int nx = 0, ny = 0;         // grid nodes
  double template_ms = 0;     // boundary fit and template (0 when the node already had it)
  double factor_ms = 0;       // assembling and factorising the Laplacian (0 when kept)
  double rhs_ms = 0;          // rasterising f from the region and its detail strokes
  double solve_ms = 0;        // the two triangular solves and the extension beyond Ω
  bool factor_reused = false; // the boundary's factorisation was kept from an earlier build
};

class ReliefSurface {
 public:
  // The height field of a relief node (any validated relief), solved once per revision of its
  // curve, grid, radius and detail parameters and kept in the node's derived data (shared by
  // copies of the node and its tree); a node without derived data for its parameters (not in
  // a tree, or changed by hand since) is solved now. Throws blot::Error for a region without
  // interior, NodeError naming the list for a detail stroke that cannot be used.
  static std::shared_ptr<const ReliefSurface> of(const Node& n);
  // The same, solved now: reuses the factorisation kept in the node's derived data (when it
  // was made for the same boundary) unless fresh_factor is set (used by the benchmarks to
  // time a full build).
  static std::shared_ptr<const ReliefSurface> build(const Node& n, bool fresh_factor);

  // φ at a point of the plane (world units) and its gradient, Hessian (xx, xy, yy) when
  // asked for; continued smoothly beyond Ω (so the shell's wall is cut cleanly by s).
  double height(const Vec2& p, Vec2* grad = nullptr, double* hessian = nullptr) const;
  // The region's signed distance (negative in Ω) from its template.
  const Template2D& region() const { return *tpl_; }
  // S: half the larger side of the boundary's box (the unit of f, q, p, γ, band, thickness).
  double size() const { return size_; }
  // Range of φ over the grid, and bounds on |∇φ| and the Hessian's norm (for the field's
  // bounding box and Lipschitz bound).
  double minHeight() const { return lo_; }
  double maxHeight() const { return hi_; }
  double maxSlope() const { return slope_; }
  double maxCurvature() const { return curv_; }
  // Grid values (row-major, the template's grid): φ and the f that was solved for.
  const std::vector<double>& heights() const { return phi_; }
  const std::vector<double>& laplacians() const { return f_; }
  const ReliefStats& stats() const { return stats_; }

 private:
  std::shared_ptr<const Template2D> tpl_;
  std::vector<double> phi_, f_;
  double size_ = 1, lo_ = 0, hi_ = 0, slope_ = 0, curv_ = 0;
  ReliefStats stats_;
  friend struct ReliefBuilder;
};

}  // namespace blot::blobtree
