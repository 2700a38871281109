#include "blot/blobtree/poisson2d.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cmath>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

struct PoissonGrid::Impl {
  std::vector<int> unknown;   // node -> unknown index, or -1
  std::vector<int> node;      // unknown index -> node
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
};

PoissonGrid::PoissonGrid(int nx, int ny, double h, const std::vector<char>& inside)
    : nx_(nx), ny_(ny), h_(h), impl_(std::make_unique<Impl>()) {
  if (nx < 3 || ny < 3 || double(nx) * double(ny) > 64e6) throw Error("Poisson grid size must be 3..8000 per side");
  if (!(h > 0) || !std::isfinite(h)) throw Error("Poisson grid spacing must be a positive number");
  const std::size_t n = std::size_t(nx) * std::size_t(ny);
  if (inside.size() != n) throw Error("Poisson grid mask must have one entry per node");
  Impl& m = *impl_;
  m.unknown.assign(n, -1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(nx) + std::size_t(i);
      if (!inside[k]) continue;
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) throw Error("Poisson grid: the border nodes must be outside");
      m.unknown[k] = int(m.node.size());
      m.node.push_back(int(k));
    }
  if (m.node.empty()) throw Error("Poisson grid: the region has no inside nodes");
  // -Δ_h on the unknowns: 4 on the diagonal, -1 to each inside neighbour (scaled by 1/h²
  // on the right-hand side instead, so the matrix does not depend on h).
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(5 * m.node.size());
  const int off[4] = {1, -1, nx, -nx};
  for (std::size_t u = 0; u < m.node.size(); ++u) {
    t.emplace_back(int(u), int(u), 4.0);
    for (int o : off) {
      const int v = m.unknown[std::size_t(m.node[u] + o)];
      if (v >= 0 && v < int(u)) t.emplace_back(int(u), v, -1.0);  // lower triangle only
    }
  }
  Eigen::SparseMatrix<double> A(int(m.node.size()), int(m.node.size()));
  A.setFromTriplets(t.begin(), t.end());
  m.ldlt.compute(A);
  if (m.ldlt.info() != Eigen::Success) throw Error("Poisson grid: the factorisation failed");
}

PoissonGrid::~PoissonGrid() = default;
PoissonGrid::PoissonGrid(PoissonGrid&&) noexcept = default;
PoissonGrid& PoissonGrid::operator=(PoissonGrid&&) noexcept = default;

std::size_t PoissonGrid::unknowns() const { return impl_->node.size(); }

std::vector<double> PoissonGrid::solve(const std::vector<double>& f, const std::vector<double>& boundary) const {
  const Impl& m = *impl_;
  const std::size_t n = std::size_t(nx_) * std::size_t(ny_);
  if (f.size() != n || boundary.size() != n) throw Error("Poisson solve: f and the boundary need one value per node");
  // -Δ_h φ = -f, with the known neighbours moved to the right-hand side:
  // 4 φ_u - Σ_inside φ_v = -h² f_u + Σ_outside g_v.
  Eigen::VectorXd b(int(m.node.size()));
  const int off[4] = {1, -1, nx_, -nx_};
  for (std::size_t u = 0; u < m.node.size(); ++u) {
    const std::size_t k = std::size_t(m.node[u]);
    double r = -h_ * h_ * f[k];
    for (int o : off) {
      const std::size_t w = std::size_t(int(k) + o);
      if (m.unknown[w] < 0) r += boundary[w];
    }
    b[int(u)] = r;
  }
  const Eigen::VectorXd x = m.ldlt.solve(b);
  std::vector<double> phi = boundary;
  for (std::size_t u = 0; u < m.node.size(); ++u) phi[std::size_t(m.node[u])] = x[int(u)];
  return phi;
}

}  // namespace blot::blobtree
