#include "blot/blobtree/curve2d.h"

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Thin-plate kernel on the squared distance d = r^2: phi = r^2 log r = d log(d) / 2.
inline double phiSq(double d) { return d > 0 ? 0.5 * d * std::log(d) : 0.0; }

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
    if (pts.size() < 3 || std::abs(signedArea(pts)) <= 0)
      throw Error("contour " + std::to_string(k) + " encloses no area (" +
                  std::to_string(pts.size()) + " distinct points); a curve needs a closed contour");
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

  // Assemble the saddle-point system [A Q; Q^T 0][w; p] = [h; 0].
  auto t_start = std::chrono::steady_clock::now();
  const Eigen::Index m = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m + 3, m + 3);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + 3);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Vec2& qi = kept[static_cast<std::size_t>(i)].q;
    for (Eigen::Index j = 0; j < i; ++j) {
      Vec2 d = qi - kept[static_cast<std::size_t>(j)].q;
      double v = phiSq(dot(d, d));
      K(i, j) = v;
      K(j, i) = v;
    }
    K(i, m) = K(m, i) = 1.0;
    K(i, m + 1) = K(m + 1, i) = qi.x;
    K(i, m + 2) = K(m + 2, i) = qi.y;
    rhs(i) = kept[static_cast<std::size_t>(i)].h;
  }

  // Solve with partial-pivoting LU (the matrix is symmetric indefinite, so not Cholesky);
  // fall back to full pivoting if the residual is poor.
  Eigen::VectorXd sol = K.partialPivLu().solve(rhs);
  auto residual = [&](const Eigen::VectorXd& x) {
    return (K * x - rhs).norm() / std::max(rhs.norm(), 1e-300);
  };
  double res = sol.allFinite() ? residual(sol) : std::numeric_limits<double>::infinity();
  if (!(res < 1e-8)) {
    sol = K.fullPivLu().solve(rhs);
    res = sol.allFinite() ? residual(sol) : std::numeric_limits<double>::infinity();
    if (!(res < 1e-6))
      throw Error("the variational curve system is singular (relative residual " + num(res) +
                  "); the contour samples are degenerate (collinear or coincident)");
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
  double v = p0_ + p1_ * q.x + p2_ * q.y;
  for (std::size_t j = 0; j < cx_.size(); ++j) {
    double dx = q.x - cx_[j], dy = q.y - cy_[j];
    v += w_[j] * phiSq(dx * dx + dy * dy);
  }
  return v;
}

double VariationalCurve::valueAndGradient(const Vec2& p, Vec2& grad) const {
  Vec2 q = (p - origin_) * scale_;
  double v = p0_ + p1_ * q.x + p2_ * q.y;
  double gx = p1_, gy = p2_;
  for (std::size_t j = 0; j < cx_.size(); ++j) {
    double dx = q.x - cx_[j], dy = q.y - cy_[j];
    double d = dx * dx + dy * dy;
    if (d <= 0) continue;
    // d phi / d x = (x - c)(2 log r + 1) = (x - c)(log d + 1), which tends to 0 at c.
    double l = std::log(d);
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
