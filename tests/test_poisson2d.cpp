// The Poisson solve of relief regions (blobtree/poisson2d.h): a paraboloid over a disc is
// reproduced exactly (the 5-point Laplacian is exact for quadratics), with zero boundary values
// it converges at first order in h (second order with the boundary placed between nodes), a region with two holes keeps them, re-solving with a new
// f reuses the factorisation and is linear, and bad grids are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/poisson2d.h"

using blot::blobtree::PoissonGrid;

namespace {

struct Disc {
  int n;
  double h, R;
  std::vector<char> inside;
  double x(int i) const { return (i - (n - 1) / 2.0) * h; }
};

Disc disc(int n, double R) {
  Disc d{n, 2.4 * R / (n - 1), R, std::vector<char>(std::size_t(n) * std::size_t(n), 0)};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) d.inside[std::size_t(j * n + i)] = std::hypot(d.x(i), d.x(j)) < R;
  return d;
}

}  // namespace

TEST(Poisson2D, ParaboloidOverADiscIsExact) {
  // Δφ = -4 with φ = R² - r² given outside: φ = R² - r² at every node.
  const Disc d = disc(101, 1.0);
  PoissonGrid g(d.n, d.n, d.h, d.inside);
  EXPECT_GT(g.unknowns(), 5000u);
  std::vector<double> f(d.inside.size(), -4.0), bc(d.inside.size());
  for (int j = 0; j < d.n; ++j)
    for (int i = 0; i < d.n; ++i) bc[std::size_t(j * d.n + i)] = 1 - d.x(i) * d.x(i) - d.x(j) * d.x(j);
  const std::vector<double> phi = g.solve(f, bc);
  double worst = 0;
  for (int j = 0; j < d.n; ++j)
    for (int i = 0; i < d.n; ++i)
      worst = std::max(worst, std::abs(phi[std::size_t(j * d.n + i)] - (1 - d.x(i) * d.x(i) - d.x(j) * d.x(j))));
  EXPECT_LT(worst, 1e-10);
}

TEST(Poisson2D, ZeroBoundaryConvergesToTheParaboloid) {
  // With φ = 0 on the staircase boundary the error at the centre is O(h): halving h at
  // least roughly halves it, and it stays below 2h.
  double prev = 0;
  for (int n : {41, 81, 161}) {
    const Disc d = disc(n, 1.0);
    PoissonGrid g(d.n, d.n, d.h, d.inside);
    const std::vector<double> phi = g.solve(std::vector<double>(d.inside.size(), -4.0), std::vector<double>(d.inside.size(), 0.0));
    const double err = std::abs(phi[std::size_t((n / 2) * n + n / 2)] - 1.0);
    EXPECT_LT(err, 2 * d.h) << n;
    if (prev > 0) {
      EXPECT_LT(err, 0.75 * prev) << n;
    }
    prev = err;
  }
}

TEST(Poisson2D, BoundaryBetweenNodesConvergesAtSecondOrder) {
  // The level-set form (Gibou et al. 2002) places φ = 0 where r - R crosses zero between
  // nodes: the largest error over the disc falls about fourfold per halving of h, and is far
  // below the staircase mask's.
  double prev = 0;
  for (int n : {41, 81, 161}) {
    const Disc d = disc(n, 1.0);
    std::vector<double> ls(d.inside.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) ls[std::size_t(j * n + i)] = std::hypot(d.x(i), d.x(j)) - 1.0;
    PoissonGrid g(n, n, d.h, ls);
    const std::vector<double> phi = g.solve(std::vector<double>(ls.size(), -4.0), std::vector<double>(ls.size(), 0.0));
    double worst = 0;
    for (std::size_t k = 0; k < ls.size(); ++k)
      if (ls[k] < 0) worst = std::max(worst, std::abs(phi[k] - (-ls[k]) * (2 + ls[k])));  // 1 - r²
    EXPECT_LT(worst, 0.5 * d.h * d.h) << n;
    if (prev > 0) {
      EXPECT_LT(worst, 0.35 * prev) << n;
    }
    prev = worst;
  }
  // NaN in the level set is refused.
  std::vector<double> bad(25, 1.0);
  bad[12] = std::nan("");
  EXPECT_THROW(PoissonGrid(5, 5, 0.1, bad), blot::Error);
}

TEST(Poisson2D, HolesStayHolesAndSolvesAreLinear) {
  // A disc with two holes (Dirichlet 0 inside them): φ is 0 on the holes and positive in the
  // region; solving for f1 + f2 equals the sum of the solves (the factorisation is reused).
  Disc d = disc(81, 1.0);
  auto hole = [&](double cx, double cy, double r) {
    for (int j = 0; j < d.n; ++j)
      for (int i = 0; i < d.n; ++i)
        if (std::hypot(d.x(i) - cx, d.x(j) - cy) < r) d.inside[std::size_t(j * d.n + i)] = 0;
  };
  hole(-0.45, 0, 0.2);
  hole(0.45, 0.1, 0.25);
  PoissonGrid g(d.n, d.n, d.h, d.inside);
  const std::size_t N = d.inside.size();
  std::vector<double> f1(N, -1.0), f2(N), zero(N, 0.0);
  for (std::size_t k = 0; k < N; ++k) f2[k] = -std::sin(double(k % 17));
  const std::vector<double> a = g.solve(f1, zero), b = g.solve(f2, zero);
  std::vector<double> f12(N);
  for (std::size_t k = 0; k < N; ++k) f12[k] = f1[k] + f2[k];
  const std::vector<double> c = g.solve(f12, zero);
  for (std::size_t k = 0; k < N; ++k) {
    EXPECT_NEAR(c[k], a[k] + b[k], 1e-12);
    if (!d.inside[k]) {
      EXPECT_EQ(a[k], 0.0);
    } else {
      EXPECT_GT(a[k], 0.0) << "a bump (Δφ < 0) is positive inside";
    }
  }
}

TEST(Poisson2D, BadGridsAreRefused) {
  EXPECT_THROW(PoissonGrid(2, 5, 1, std::vector<char>(10, 0)), blot::Error);
  EXPECT_THROW(PoissonGrid(5, 5, 0, std::vector<char>(25, 0)), blot::Error);
  EXPECT_THROW(PoissonGrid(5, 5, 1, std::vector<char>(24, 0)), blot::Error);
  EXPECT_THROW(PoissonGrid(5, 5, 1, std::vector<char>(25, 0)), blot::Error) << "no inside nodes";
  std::vector<char> border(25, 0);
  border[0] = 1;
  EXPECT_THROW(PoissonGrid(5, 5, 1, border), blot::Error) << "border node inside";
  std::vector<char> one(25, 0);
  one[12] = 1;
  PoissonGrid g(5, 5, 1, one);
  EXPECT_THROW(g.solve(std::vector<double>(3), std::vector<double>(25)), blot::Error);
  // One unknown with boundary 1 all round and f = 0: the mean of the neighbours.
  EXPECT_NEAR(g.solve(std::vector<double>(25, 0.0), std::vector<double>(25, 1.0))[12], 1.0, 1e-15);
}
