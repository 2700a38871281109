#include "blot/blobtree/poisson2d.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

struct PoissonGrid::Impl {
  std::vector<int> unknown;   // node -> unknown index, or -1
  std::vector<int> node;      // unknown index -> node
  // Per unknown and direction (+x, -x, +y, -y): 1/θ for an arm that ends at the boundary
  // (θ = 1 on a plain mask), 0 for an arm to another unknown.
  std::vector<std::array<double, 4>> arm;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
};

namespace {
void checkSize(int nx, int ny, double h, std::size_t entries) {
  if (nx < 3 || ny < 3 || double(nx) * double(ny) > 64e6) throw Error("Poisson grid size must be 3..8000 per side");
  if (!(h > 0) || !std::isfinite(h)) throw Error("Poisson grid spacing must be a positive number");
  if (entries != std::size_t(nx) * std::size_t(ny)) throw Error("Poisson grid mask must have one entry per node");
}
// Below this fraction of a cell the boundary is taken to be at the node itself: keeps the
// diagonal (1/θ) bounded, so the factorisation stays well conditioned.
constexpr double kMinTheta = 1e-3;
}  // namespace

PoissonGrid::PoissonGrid(int nx, int ny, double h, const std::vector<char>& inside)
    : nx_(nx), ny_(ny), h_(h), impl_(std::make_unique<Impl>()) {
  checkSize(nx, ny, h, inside.size());
  factorise(inside, nullptr);
}

PoissonGrid::PoissonGrid(int nx, int ny, double h, const std::vector<double>& levelset)
    : nx_(nx), ny_(ny), h_(h), impl_(std::make_unique<Impl>()) {
  checkSize(nx, ny, h, levelset.size());
  std::vector<char> inside(levelset.size());
  for (std::size_t k = 0; k < levelset.size(); ++k) {
    if (std::isnan(levelset[k])) throw Error("Poisson grid: the level set is NaN at node " + std::to_string(k));
    inside[k] = levelset[k] < 0;
  }
  factorise(inside, &levelset);
}

void PoissonGrid::factorise(const std::vector<char>& inside, const std::vector<double>* levelset) {
  const int nx = nx_, ny = ny_;
  const std::size_t n = inside.size();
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
  // -Δ_h on the unknowns (scaled by h², which goes to the right-hand side instead, so the
  // matrix does not depend on h): per arm +1 on the diagonal and -1 to an inside neighbour,
  // or +1/θ on the diagonal for an arm that ends at the boundary (its value goes to the
  // right-hand side).
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(5 * m.node.size());
  m.arm.assign(m.node.size(), {0, 0, 0, 0});
  const int off[4] = {1, -1, nx, -nx};
  for (std::size_t u = 0; u < m.node.size(); ++u) {
    const std::size_t k = std::size_t(m.node[u]);
    double diag = 0;
    for (int d = 0; d < 4; ++d) {
      const std::size_t w = std::size_t(int(k) + off[d]);
      const int v = m.unknown[w];
      if (v >= 0) {
        diag += 1;
        if (v < int(u)) t.emplace_back(int(u), v, -1.0);  // lower triangle only
        continue;
      }
      double theta = 1;
      if (levelset) {
        // The level set is linear along the arm: it is zero at θ = φ_P / (φ_P - φ_N).
        const double a = (*levelset)[k], b = (*levelset)[w];
        theta = std::clamp(a / (a - b), kMinTheta, 1.0);
      }
      m.arm[u][std::size_t(d)] = 1 / theta;
      diag += 1 / theta;
    }
    t.emplace_back(int(u), int(u), diag);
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
  // Σ_arms φ_u / θ - Σ_inside φ_v = -h² f_u + Σ_outside g_v / θ.
  Eigen::VectorXd b(int(m.node.size()));
  const int off[4] = {1, -1, nx_, -nx_};
  for (std::size_t u = 0; u < m.node.size(); ++u) {
    const std::size_t k = std::size_t(m.node[u]);
    double r = -h_ * h_ * f[k];
    for (int d = 0; d < 4; ++d)
      if (m.arm[u][std::size_t(d)] > 0) r += boundary[std::size_t(int(k) + off[d])] * m.arm[u][std::size_t(d)];
    b[int(u)] = r;
  }
  const Eigen::VectorXd x = m.ldlt.solve(b);
  std::vector<double> phi = boundary;
  for (std::size_t u = 0; u < m.node.size(); ++u) phi[std::size_t(m.node[u])] = x[int(u)];
  return phi;
}

}  // namespace blot::blobtree
