// The Poisson solve behind relief regions (seed 000, RegionSketch: "Δφ = f in Ω, φ = g on
// ∂Ω", solved with a sparse Cholesky factorisation that is kept, so changing f re-solves
// without refactoring). Ω is given as the nodes of a regular grid that are inside it; every
// other node is a Dirichlet node whose value is given. The 5-point Laplacian
// (φ(x±h) + φ(y±h) − 4φ) / h² is exact for quadratics, so a paraboloid is reproduced to
// rounding wherever its boundary values are given exactly.
//
// The matrix of the interior nodes, −Δ_h, is symmetric positive definite; it is factorised once
// (Eigen's SimplicialLDLT after an AMD ordering) and each solve is two triangular sweeps.
//
// Given a level-set function of Ω (negative inside, e.g. a signed distance) instead of a
// mask, the boundary is placed where that function crosses zero between a node and its
// neighbour, at a fraction θ of the spacing, and the stencil's arm to the outside neighbour
// is replaced by one of length θh ending at the boundary value (Gibou, Fedkiw, Cheng & Kang,
// "A second-order-accurate symmetric discretization of the Poisson equation on irregular
// domains", J. Comput. Phys. 176, 2002): (g − φ_P)/θ in place of φ_N − φ_P. The matrix stays
// symmetric positive definite and the solution is second-order accurate.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

namespace blot::blobtree {

class PoissonGrid {
 public:
  // An nx x ny grid of spacing h (node (i, j) at index j nx + i); inside[k] marks the unknown
  // nodes. The border of the grid must be outside (a Dirichlet node). Throws blot::Error for
  // a bad size or mask, or when there are no unknowns.
  PoissonGrid(int nx, int ny, double h, const std::vector<char>& inside);
  // The region {levelset < 0} with its boundary located between nodes (see above); the
  // boundary values of solve() are then read at the outside neighbour as the value at the
  // crossing point.
  PoissonGrid(int nx, int ny, double h, const std::vector<double>& levelset);
  ~PoissonGrid();
  PoissonGrid(PoissonGrid&&) noexcept;
  PoissonGrid& operator=(PoissonGrid&&) noexcept;

  // φ at every node: Δ_h φ = f at the inside nodes, φ = boundary at the others (both arrays
  // of nx ny values; f is read only inside, boundary only outside).
  std::vector<double> solve(const std::vector<double>& f, const std::vector<double>& boundary) const;

  std::size_t unknowns() const;
  int nx() const { return nx_; }
  int ny() const { return ny_; }

 private:
  struct Impl;
  void factorise(const std::vector<char>& inside, const std::vector<double>* levelset);
  int nx_ = 0, ny_ = 0;
  double h_ = 1;
  std::unique_ptr<Impl> impl_;
};

}  // namespace blot::blobtree
