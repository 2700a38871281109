#include "blot/blobtree/curve2d.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/isa.h"
#include "isa_dispatch.h"
#include "thin_plate.h"

namespace blot::blobtree {

namespace {

using detail::logNormal;
using detail::phiSq;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// col[i] = phi(|c_i - c_j|^2) for j < i < m: the part of the kernel matrix's column j below the
// diagonal, built per instruction set (isa_dispatch.h).
struct ThinPlateColumn {
  static void run(const double* __restrict cx, const double* __restrict cy, std::size_t j, std::size_t m,
                  double* __restrict col) {
    const double x = cx[j], y = cy[j];
    for (std::size_t i = j + 1; i < m; ++i) {
      const double dx = cx[i] - x, dy = cy[i] - y;
      col[i] = phiSq(dx * dx + dy * dy);
    }
  }
};

// sum_j w_j phi(|q - c_j|^2) over n centres, built per instruction set (isa_dispatch.h): eight
// partial sums, centre j in sum j mod 8, added in a fixed order at the end, so that the vector
// width does not change the result.
struct ThinPlateSum {
  static void run(const double* __restrict cx, const double* __restrict cy, const double* __restrict w,
                  std::size_t n, double qx, double qy, double& out) {
    constexpr std::size_t kLanes = 8;
    double acc[kLanes] = {};
    std::size_t j = 0;
    for (; j + kLanes <= n; j += kLanes)
      for (std::size_t l = 0; l < kLanes; ++l) {
        const double dx = qx - cx[j + l], dy = qy - cy[j + l];
        acc[l] += w[j + l] * phiSq(dx * dx + dy * dy);
      }
    for (std::size_t l = 0; j + l < n; ++l) {
      const double dx = qx - cx[j + l], dy = qy - cy[j + l];
      acc[l] += w[j + l] * phiSq(dx * dx + dy * dy);
    }
    out = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  }
};

struct Centre {
  Vec2 q;    // unit-box position
  double h;  // constraint value
};

}  // namespace

bool pointInPolygon(const Vec2& p, std::span<const Vec2> poly) {
  bool inside = false;
  std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      inside = !inside;
  }
  return inside;
}

std::vector<int> contourDepths(std::span<const std::vector<Vec2>> contours) {
  std::vector<int> depth(contours.size(), 0);
  for (std::size_t i = 0; i < contours.size(); ++i)
    for (std::size_t j = 0; j < contours.size(); ++j)
      if (i != j && !contours[i].empty() && contours[j].size() >= 3 &&
          pointInPolygon(contours[i][0], contours[j]))
        ++depth[i];
  return depth;
}

VariationalCurve VariationalCurve::fitContours(std::span<const std::vector<Vec2>> input,
                                               const CurveFitOptions& opt) {
  VariationalCurve c;
  if (input.empty()) throw Error("no contours to fit a curve to");

  // Validate the contours: finite points, an extent.
  for (std::size_t k = 0; k < input.size(); ++k)
    for (std::size_t i = 0; i < input[k].size(); ++i) {
      if (!isFinite(input[k][i]))
        throw Error("contour " + std::to_string(k) + ", point " + std::to_string(i) +
                    " is not finite; filter the stroke first");
      c.bounds_.extend(input[k][i]);
    }
  const double side = std::max(c.bounds_.size().x, c.bounds_.size().y);
  if (!(side > 0) || !std::isfinite(side)) throw Error("the contours have no extent");

  // Drop consecutive coincident points (they would give coincident centres and tangents of
  // zero length), then require an enclosed area.
  const double dup_px = opt.merge_tolerance * side;
  double total_len = 0;
  std::size_t total_pts = 0;
  for (std::size_t k = 0; k < input.size(); ++k) {
    std::vector<Vec2> pts;
    for (const Vec2& p : input[k])
      if (pts.empty() || length(p - pts.back()) > dup_px) pts.push_back(p);
    while (pts.size() > 1 && length(pts.back() - pts.front()) <= dup_px) pts.pop_back();
    c.merged_ += input[k].size() - pts.size();
    // An area below a millionth of the contour's own bounding square is a line drawn back
    // and forth (its points collinear up to rounding).
    Vec2 lo = pts.front(), hi = pts.front();
    for (const Vec2& p : pts) lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    const double own = std::max(hi.x - lo.x, hi.y - lo.y);
    if (pts.size() < 3)
      throw Error("contour " + std::to_string(k) + " encloses no area (only " + std::to_string(pts.size()) +
                  " distinct points); a curve needs a closed contour");
    if (!(std::abs(signedArea(pts)) > 1e-6 * own * own))
      throw Error("contour " + std::to_string(k) +
                  " encloses no area (its points lie on a line); a curve needs a closed contour");
    for (std::size_t i = 0; i < pts.size(); ++i)
      total_len += length(pts[(i + 1) % pts.size()] - pts[i]);
    total_pts += pts.size();
    c.contours_.push_back(std::move(pts));
  }

  // Orient by nesting depth: outer boundaries counter-clockwise, holes clockwise, so the
  // interior is always on the left.
  c.depths_ = contourDepths(c.contours_);
  for (std::size_t k = 0; k < c.contours_.size(); ++k) {
    bool want_ccw = c.depths_[k] % 2 == 0;
    if ((signedArea(c.contours_[k]) > 0) != want_ccw)
      std::reverse(c.contours_[k].begin() + 1, c.contours_[k].end());
  }

  // Normalise to the unit box (the larger side of the bounds maps to 1).
  c.origin_ = c.bounds_.lo;
  c.scale_ = 1.0 / side;
  auto toUnit = [&](const Vec2& p) { return (p - c.origin_) * c.scale_; };

  // Subsample very long inputs so that the dense solve stays interactive.
  std::size_t stride = 1;
  if (2 * total_pts > opt.max_centres && opt.max_centres >= 12)
    stride = (2 * total_pts + opt.max_centres - 1) / opt.max_centres;

  // Constraints: h = 0 at each sample, h = +1 at the sample moved inward by k along the
  // left normal (central-difference tangent); k shrinks where the contour passes closer than
  // the offset (half the local feature size), and the offset is dropped if it never fits.
  std::vector<Vec2> all_on;  // every on-curve sample in the unit box, for the feature test
  for (const auto& pts : c.contours_)
    for (std::size_t i = 0; i < pts.size(); i += stride) all_on.push_back(toUnit(pts[i]));
  std::vector<Centre> centres;
  c.spacing_ = total_len / static_cast<double>(total_pts) * static_cast<double>(stride);
  for (const auto& pts : c.contours_) {
    std::size_t n = pts.size();
    const bool ccw = signedArea(pts) > 0;
    double len = 0;
    for (std::size_t i = 0; i < n; ++i) len += length(pts[(i + 1) % n] - pts[i]);
    double k0 =
        opt.offset_fraction * len / static_cast<double>(n) * static_cast<double>(stride) * c.scale_;
    for (std::size_t i = 0; i < n; i += stride) {
      Vec2 q = toUnit(pts[i]);
      centres.push_back({q, 0.0});
      Vec2 t = normalize(pts[(i + stride) % n] - pts[(i + n - stride % n) % n]);
      if (t == Vec2{0, 0}) continue;
      Vec2 nrm = perpLeft(t);
      double k = k0;
      bool placed = false;
      for (int attempt = 0; attempt < 4 && !placed; ++attempt, k *= 0.5) {
        Vec2 o = q + nrm * k;
        double nearest = std::numeric_limits<double>::infinity();
        for (const Vec2& s : all_on) nearest = std::min(nearest, dot(o - s, o - s));
        bool on_side = pointInPolygon(o / c.scale_ + c.origin_, pts) == ccw;
        if (std::sqrt(nearest) >= 0.9 * k && on_side) {
          centres.push_back({o, 1.0});
          placed = true;
        }
      }
      if (!placed) ++c.dropped_offsets_;
    }
  }

  // Merge coincident centres: sweep in x order; equal constraints keep one copy, and an
  // on-curve constraint wins over an offset at the same place.
  std::vector<std::size_t> order(centres.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return centres[a].q.x < centres[b].q.x; });
  std::vector<char> removed(centres.size(), 0);
  const double tol = opt.merge_tolerance, tol2 = tol * tol;
  for (std::size_t a = 0; a < order.size(); ++a) {
    std::size_t i = order[a];
    if (removed[i]) continue;
    for (std::size_t b = a + 1; b < order.size() && centres[order[b]].q.x - centres[i].q.x <= tol;
         ++b) {
      std::size_t j = order[b];
      if (removed[j]) continue;
      Vec2 d = centres[j].q - centres[i].q;
      if (dot(d, d) > tol2) continue;
      if (centres[i].h != 0 && centres[j].h == 0) {
        removed[i] = 1;
        break;
      }
      removed[j] = 1;
    }
  }
  std::vector<Centre> kept;
  for (std::size_t i = 0; i < centres.size(); ++i)
    if (!removed[i]) kept.push_back(centres[i]);
  c.merged_ += centres.size() - kept.size();

  // Solve the saddle-point system [A P; P^T 0][w; p] = [h; 0] (A_ij = phi(|c_i - c_j|),
  // P_i = (1, x_i, y_i)) by the null-space method. The thin-plate kernel is conditionally
  // positive definite of order 2: w^T A w > 0 for every w != 0 with P^T w = 0. With the QR
  // factorisation P = Q [R; 0] (three Householder reflections), w = Q [0; g] satisfies
  // P^T w = 0 for any g, and the system reduces to
  //   (Q^T A Q)_22 g = (Q^T h)_2       (symmetric positive definite: Cholesky),
  //   R p = (Q^T h)_1 - (Q^T A Q)_12 g.
  // This is half the flops of LU on the full system, and is done in place in one matrix
  // (a second m x m matrix costs as much again in first-touch page faults).
  auto t_start = std::chrono::steady_clock::now();
  const Eigen::Index m = static_cast<Eigen::Index>(kept.size());
  Eigen::VectorXd rhs(m);
  Eigen::MatrixXd P(m, 3);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Vec2& qi = kept[static_cast<std::size_t>(i)].q;
    P(i, 0) = 1.0;
    P(i, 1) = qi.x;
    P(i, 2) = qi.y;
    rhs(i) = kept[static_cast<std::size_t>(i)].h;
  }
  // The kernel matrix, lower triangle only (the diagonal phi(0) = 0); column j holds
  // phi(|c_i - c_j|) for i >= j, filled in parallel by columns.
  Eigen::MatrixXd A(m, m);
  std::vector<double> kx(kept.size()), ky(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) kx[i] = kept[i].q.x, ky[i] = kept[i].q.y;
  const Isa isa = activeIsa();
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, m, 16),
                    [&](const tbb::blocked_range<Eigen::Index>& r) {
                      for (Eigen::Index j = r.begin(); j < r.end(); ++j) {
                        double* col = A.col(j).data();
                        col[j] = 0.0;
                        detail::runFor<ThinPlateColumn>(isa, kx.data(), ky.data(), std::size_t(j), std::size_t(m), col);
                      }
                    });

  Eigen::VectorXd sol;
  double res = std::numeric_limits<double>::infinity();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(P);
  const Eigen::MatrixXd& qrm = qr.matrixQR();
  const double rmin = std::min({std::abs(qrm(0, 0)), std::abs(qrm(1, 1)), std::abs(qrm(2, 2))});
  if (m > 3 && rmin > 1e-10 * std::sqrt(static_cast<double>(m))) {
    // A <- H_k A H_k for the reflections H_k = I - tau v v^T (v_k = 1 below k zeros): with
    // a = A v, H A H = A - v p^T - p v^T where p = tau a - (tau^2 v.a / 2) v, a symmetric
    // rank-2 update of the lower triangle.
    auto sym = A.selfadjointView<Eigen::Lower>();
    Eigen::VectorXd v(m), av(m);
    for (Eigen::Index k = 0; k < 3; ++k) {
      const double tau = qr.hCoeffs()(k);
      v.setZero();
      v(k) = 1.0;
      v.tail(m - k - 1) = qrm.col(k).tail(m - k - 1);
      av.noalias() = sym * v;
      const Eigen::VectorXd pk = tau * av - (0.5 * tau * tau * v.dot(av)) * v;
      sym.rankUpdate(v, pk, -1.0);
    }
    const Eigen::VectorXd g = qr.householderQ().adjoint() * rhs;
    const Eigen::Index n = m - 3;
    auto B22 = A.bottomRightCorner(n, n);
    // Keep B22 for the residual check: mirror its lower triangle into the (unused) strict
    // upper triangle and save the diagonal, which the in-place Cholesky overwrites.
    B22.triangularView<Eigen::StrictlyUpper>() = B22.transpose();
    const Eigen::VectorXd diag = B22.diagonal();
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(B22);
    if (llt.info() == Eigen::Success) {
      Eigen::VectorXd gamma = llt.solve(g.tail(n));
      // Relative residual of the reduced system (the Q-rotated residual of the full one).
      Eigen::VectorXd r = diag.cwiseProduct(gamma) - g.tail(n);
      r.noalias() += B22.triangularView<Eigen::StrictlyUpper>() * gamma;
      r.noalias() += B22.triangularView<Eigen::StrictlyUpper>().transpose() * gamma;
      res = r.norm() / std::max(rhs.norm(), 1e-300);
      // The affine part: R p = g_1 - B_12 gamma (B_12 is the lower-left block transposed).
      Eigen::Vector3d p = g.head(3) - A.bottomLeftCorner(n, 3).transpose() * gamma;
      qrm.topLeftCorner(3, 3).triangularView<Eigen::Upper>().solveInPlace(p);
      Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
      z.tail(n) = gamma;
      sol.resize(m + 3);
      sol.head(m) = qr.householderQ() * z;
      sol.tail(3) = p;
      if (!sol.allFinite()) res = std::numeric_limits<double>::infinity();
    }
  }
  if (!(res < 1e-8)) {
    // Not positive definite in floating point, or inaccurate: the full system with pivoting
    // LU (it is symmetric indefinite, so not Cholesky).
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m + 3, m + 3);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Vec2& qi = kept[static_cast<std::size_t>(i)].q;
      for (Eigen::Index j = 0; j < i; ++j) {
        Vec2 d = qi - kept[static_cast<std::size_t>(j)].q;
        K(i, j) = K(j, i) = phiSq(dot(d, d));
      }
      for (Eigen::Index k = 0; k < 3; ++k) K(i, m + k) = K(m + k, i) = P(i, k);
    }
    Eigen::VectorXd full_rhs = Eigen::VectorXd::Zero(m + 3);
    full_rhs.head(m) = rhs;
    auto residual = [&](const Eigen::VectorXd& x) {
      return (K * x - full_rhs).norm() / std::max(full_rhs.norm(), 1e-300);
    };
    sol = K.partialPivLu().solve(full_rhs);
    res = sol.allFinite() ? residual(sol) : std::numeric_limits<double>::infinity();
    if (!(res < 1e-8)) {
      sol = K.fullPivLu().solve(full_rhs);
      res = sol.allFinite() ? residual(sol) : std::numeric_limits<double>::infinity();
      if (!(res < 1e-6))
        throw Error("the variational curve system is singular (relative residual " + num(res) +
                    "); the contour samples are degenerate (collinear or coincident)");
    }
  }
  c.solve_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();

  c.cx_.resize(kept.size());
  c.cy_.resize(kept.size());
  c.w_.resize(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    c.cx_[i] = kept[i].q.x;
    c.cy_[i] = kept[i].q.y;
    c.w_[i] = sol(static_cast<Eigen::Index>(i));
  }
  c.p0_ = sol(m);
  c.p1_ = sol(m + 1);
  c.p2_ = sol(m + 2);
  return c;
}

double VariationalCurve::value(const Vec2& p) const {
  // Sum the thin-plate terms and the affine part in unit-box coordinates.
  Vec2 q = (p - origin_) * scale_;
  double sum = 0;
  detail::runFor<ThinPlateSum>(activeIsa(), cx_.data(), cy_.data(), w_.data(), cx_.size(), q.x, q.y, sum);
  return (p0_ + p1_ * q.x + p2_ * q.y) + sum;
}

double VariationalCurve::valueAndGradient(const Vec2& p, Vec2& grad) const {
  Vec2 q = (p - origin_) * scale_;
  double v = p0_ + p1_ * q.x + p2_ * q.y;
  double gx = p1_, gy = p2_;
  for (std::size_t j = 0; j < cx_.size(); ++j) {
    double dx = q.x - cx_[j], dy = q.y - cy_[j];
    double d = dx * dx + dy * dy;
    if (d < std::numeric_limits<double>::min()) continue;
    // d phi / d x = (x - c)(2 log r + 1) = (x - c)(log d + 1), which tends to 0 at c.
    double l = logNormal(d);
    v += w_[j] * 0.5 * d * l;
    double f = w_[j] * (l + 1.0);
    gx += f * dx;
    gy += f * dy;
  }
  // Chain rule back to the sketch frame.
  grad = Vec2{gx, gy} * scale_;
  return v;
}

Vec2 VariationalCurve::gradient(const Vec2& p) const {
  Vec2 g;
  valueAndGradient(p, g);
  return g;
}

void VariationalCurve::values(std::span<const Vec2> p, std::span<double> out) const {
  for (std::size_t i = 0; i < p.size() && i < out.size(); ++i) out[i] = value(p[i]);
}

}  // namespace blot::blobtree
