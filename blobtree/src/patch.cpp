// Uniform bicubic B-spline surfaces and their Bézier patches (patch.h).
#include "blot/blobtree/patch.h"

#include <cmath>
#include <string>

#include "blot/blobtree/curve2d.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/node.h"

namespace blot::blobtree {

BSplineSurface::BSplineSurface(int rows, int cols, double span_u, double span_v, std::vector<Vec3> control)
    : rows_(rows), cols_(cols), span_u_(span_u), span_v_(span_v), control_(std::move(control)) {
  if (rows < 4 || cols < 4) throw Error("a patch needs at least 4 x 4 control points");
  if (control_.size() != std::size_t(rows) * std::size_t(cols))
    throw Error("a patch of " + std::to_string(rows) + " x " + std::to_string(cols) + " control points has " +
                std::to_string(control_.size()));
  if (!(span_u > 0 && span_v > 0 && std::isfinite(span_u) && std::isfinite(span_v)))
    throw Error("a patch's spans must be positive");
}

BSplineSurface BSplineSurface::of(const Node& n) {
  return BSplineSurface(int(n.patch_rows), int(n.patch_cols), n.span_u, n.span_v, n.points);
}

void BSplineSurface::basis(double t, double b[4], double d1[4], double d2[4]) {
  // The uniform cubic B-spline on one span (de Boor): b0 = (1-t)^3/6,
  // b1 = (3t^3 - 6t^2 + 4)/6, b2 = (-3t^3 + 3t^2 + 3t + 1)/6, b3 = t^3/6.
  const double s = 1 - t, t2 = t * t, t3 = t2 * t;
  b[0] = s * s * s / 6;
  b[1] = (3 * t3 - 6 * t2 + 4) / 6;
  b[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6;
  b[3] = t3 / 6;
  d1[0] = -s * s / 2;
  d1[1] = (3 * t2 - 4 * t) / 2;
  d1[2] = (-3 * t2 + 2 * t + 1) / 2;
  d1[3] = t2 / 2;
  d2[0] = s;
  d2[1] = 3 * t - 2;
  d2[2] = -3 * t + 1;
  d2[3] = t;
}

int BSplineSurface::spanOf(double x, double span, int spans, double& t) {
  const double q = std::clamp(x / span, 0.0, double(spans));
  const int i = std::min(int(q), spans - 1);
  t = q - i;
  return i;
}

SurfaceJet BSplineSurface::jet(const Vec2& uv) const {
  double tu, tv;
  const int i = spanOf(uv.x, span_u_, cols_ - 3, tu), j = spanOf(uv.y, span_v_, rows_ - 3, tv);
  double bu[4], du[4], ddu[4], bv[4], dv[4], ddv[4];
  basis(tu, bu, du, ddu);
  basis(tv, bv, dv, ddv);
  SurfaceJet s{};
  for (int b = 0; b < 4; ++b) {
    // The row's curve and its u derivatives, then weighted along v.
    Vec3 c{}, cu{}, cuu{};
    for (int a = 0; a < 4; ++a) {
      const Vec3& P = at(j + b, i + a);
      c += P * bu[a], cu += P * du[a], cuu += P * ddu[a];
    }
    s.p += c * bv[b], s.du += cu * bv[b], s.duu += cuu * bv[b];
    s.dv += c * dv[b], s.duv += cu * dv[b], s.dvv += c * ddv[b];
  }
  // Per unit of u and v rather than of the local parameters.
  const double iu = 1 / span_u_, iv = 1 / span_v_;
  s.du = s.du * iu, s.dv = s.dv * iv;
  s.duu = s.duu * (iu * iu), s.duv = s.duv * (iu * iv), s.dvv = s.dvv * (iv * iv);
  return s;
}

SurfaceClosest BSplineSurface::closest(const Vec3& p, Vec2 uv, int iterations) const {
  const Box2 D = domain();
  uv = {std::clamp(uv.x, D.lo.x, D.hi.x), std::clamp(uv.y, D.lo.y, D.hi.y)};
  SurfaceClosest out;
  for (int it = 0;; ++it) {
    const SurfaceJet s = jet(uv);
    const Vec3 r = s.p - p;
    out.uv = uv, out.jet = s, out.dist2 = dot(r, r);
    if (it == iterations) break;
    // Newton on F = |S - p|^2 / 2: grad (r.Su, r.Sv), Hessian G + r.II; Gauss-Newton (G
    // alone) where the full Hessian is not positive definite.
    const double gu = dot(r, s.du), gv = dot(r, s.dv);
    double a = dot(s.du, s.du) + dot(r, s.duu), b = dot(s.du, s.dv) + dot(r, s.duv), c = dot(s.dv, s.dv) + dot(r, s.dvv);
    if (!(a > 0 && a * c - b * b > 1e-12 * (a * c + b * b))) {
      a = dot(s.du, s.du), b = dot(s.du, s.dv), c = dot(s.dv, s.dv);
    }
    const double det = a * c - b * b;
    if (!(det > 0)) break;
    Vec2 step{-(c * gu - b * gv) / det, -(a * gv - b * gu) / det};
    // A coordinate on the border whose step points out stays there (the minimum over the
    // domain lies on its border).
    bool clipped = false;
    Vec2 next = uv + step;
    if (next.x < D.lo.x || next.x > D.hi.x) next.x = std::clamp(next.x, D.lo.x, D.hi.x), clipped = true;
    if (next.y < D.lo.y || next.y > D.hi.y) next.y = std::clamp(next.y, D.lo.y, D.hi.y), clipped = true;
    const double moved = std::abs(next.x - uv.x) / span_u_ + std::abs(next.y - uv.y) / span_v_;
    uv = next;
    out.interior = !clipped;
    if (moved < 1e-13) {
      const SurfaceJet e = jet(uv);
      out.uv = uv, out.jet = e, out.dist2 = dot(e.p - p, e.p - p);
      break;
    }
  }
  return out;
}

std::vector<std::array<Vec3, 16>> BSplineSurface::bezierPatches() const {
  // A uniform cubic B-spline span with controls (P0..P3) is the Bézier curve with controls
  // ((P0 + 4 P1 + P2) / 6, (2 P1 + P2) / 3, (P1 + 2 P2) / 3, (P1 + 4 P2 + P3) / 6); the
  // surface's spans are that map applied along u, then along v.
  static const double M[4][4] = {{1 / 6.0, 4 / 6.0, 1 / 6.0, 0},
                                 {0, 2 / 3.0, 1 / 3.0, 0},
                                 {0, 1 / 3.0, 2 / 3.0, 0},
                                 {0, 1 / 6.0, 4 / 6.0, 1 / 6.0}};
  std::vector<std::array<Vec3, 16>> out;
  for (int j = 0; j + 3 < rows_; ++j)
    for (int i = 0; i + 3 < cols_; ++i) {
      std::array<Vec3, 16> net{};
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          Vec3 q{};
          for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) q += at(j + y, i + x) * (M[b][y] * M[a][x]);
          net[4 * b + a] = q;
        }
      out.push_back(net);
    }
  return out;
}

Vec3 bezierPatchPoint(const std::array<Vec3, 16>& net, double s, double t, Vec3* ds, Vec3* dt) {
  auto bern = [](double x, double w[4], double d[4]) {
    const double y = 1 - x;
    w[0] = y * y * y, w[1] = 3 * x * y * y, w[2] = 3 * x * x * y, w[3] = x * x * x;
    d[0] = -3 * y * y, d[1] = 3 * y * y - 6 * x * y, d[2] = 6 * x * y - 3 * x * x, d[3] = 3 * x * x;
  };
  double ws[4], dws[4], wt[4], dwt[4];
  bern(s, ws, dws);
  bern(t, wt, dwt);
  Vec3 p{}, ps{}, pt{};
  for (int b = 0; b < 4; ++b)
    for (int a = 0; a < 4; ++a) {
      const Vec3& q = net[4 * b + a];
      p += q * (ws[a] * wt[b]), ps += q * (dws[a] * wt[b]), pt += q * (ws[a] * dwt[b]);
    }
  if (ds) *ds = ps;
  if (dt) *dt = pt;
  return p;
}

double contourSignedDistance(const std::vector<std::vector<Vec2>>& contours, const Vec2& q, Vec2* grad) {
  double best = std::numeric_limits<double>::infinity();
  Vec2 away{1, 0};
  bool inside = false;
  for (const std::vector<Vec2>& c : contours) {
    if (c.size() < 2) continue;
    if (c.size() >= 3 && pointInPolygon(q, c)) inside = !inside;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vec2 &a = c[i], &b = c[(i + 1) % c.size()];
      const Vec2 ab = b - a;
      const double ll = dot(ab, ab);
      const double s = ll > 0 ? std::clamp(dot(q - a, ab) / ll, 0.0, 1.0) : 0.0;
      const Vec2 d = q - (a + ab * s);
      const double l = length(d);
      if (l < best) best = l, away = l > 0 ? d / l : perpLeft(normalize(ab));
    }
  }
  if (inside) best = -best, away = -away;
  if (grad) *grad = away;
  return best;
}

}  // namespace blot::blobtree
